#include "mhg/server/served_precision.h"

#include <cstdio>
#include <stdexcept>

#include "mhg/math/simd.h"

namespace mhg::server {

namespace {

std::string describe(const MotionGap& g) {
  char line[160];
  std::snprintf(line, sizeof line, "%.2g degrees, %.2g of the scene's size at most (mean %.2g degrees, %.2g)",
                g.maxRotationDeg, g.maxPosition, g.meanRotationDeg, g.meanPosition);
  return line;
}

}  // namespace

ServedPrecision choosePrecision(const MotionTree& tree, std::shared_ptr<const NetworkBank> floats,
                                WeightPrecision requested, const PrecisionBound& bound) {
  ServedPrecision r;
  r.networks = floats;
  if (requested == WeightPrecision::Float32) {
    r.summary = "node networks served in float32";
    return r;
  }
  if (!wideSimd()) {
    r.summary = "node networks served in float32: this CPU widens float16 only in software, slower than float32";
    return r;
  }
  std::shared_ptr<const NetworkBank> halves;
  try {
    halves = std::make_shared<const NetworkBank>(floats->withPrecision(WeightPrecision::Float16));
  } catch (const std::invalid_argument& e) {
    r.summary = std::string("node networks served in float32: ") + e.what();
    return r;
  }
  // The extent positions are measured against: the networks' normalisation spans it as [-1, 1].
  r.gap = motionGap(tree, floats, halves, 2.0 * floats->normalization().scale);
  if (r.gap.maxRotationDeg <= bound.rotationDeg && r.gap.maxPosition <= bound.position) {
    r.networks = halves;
    r.summary = "node networks served in float16: motion within " + describe(r.gap) + " of float32";
  } else {
    r.summary = "node networks served in float32: in float16 the motion would be off by " + describe(r.gap) +
                ", beyond the bound";
  }
  return r;
}

bool parsePrecision(const std::string& name, WeightPrecision* out) {
  if (name == "float16")
    *out = WeightPrecision::Float16;
  else if (name == "float32")
    *out = WeightPrecision::Float32;
  else
    return false;
  return true;
}

}  // namespace mhg::server
