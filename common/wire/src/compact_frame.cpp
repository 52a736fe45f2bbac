#include "mhg/wire/compact_frame.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace mhg::wire::compact {
namespace {

constexpr double kRange = 0.70710678118654752440;  // |every component but the largest| <= 1/sqrt2
constexpr uint32_t kComponentMask = (1u << kComponentBits) - 1;
// An even number of steps puts 0 on the grid, so identity and axis rotations are exact (code
// 1023 is never written; a peer's is read as a little past the range and normalised).
constexpr uint32_t kComponentMax = kComponentMask - 1;
constexpr double kTranslationSteps = 65535.0;

// Half a quantisation step of one small component.
constexpr double kDelta = kRange / kComponentMax;

float floatDown(double v) {
  float f = static_cast<float>(v);
  if (f > v) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

float floatUp(double v) {
  float f = static_cast<float>(v);
  if (f < v) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

template <typename T>
void put(std::string* out, size_t at, T v) {
  std::memcpy(&(*out)[at], &v, sizeof v);  // little-endian hosts only (x86-64, aarch64)
}

template <typename T>
T get(const std::string& in, size_t at) {
  T v;
  std::memcpy(&v, in.data() + at, sizeof v);
  return v;
}

struct Box {
  float lo[3], step[3];
};

bool readBox(const std::string& in, Box* box) {
  if (in.size() < kHeaderBytes) return false;
  for (int k = 0; k < 3; ++k) {
    box->lo[k] = get<float>(in, 4 * k);
    box->step[k] = get<float>(in, 12 + 4 * k);
    if (!std::isfinite(box->lo[k]) || !std::isfinite(box->step[k]) || box->step[k] < 0.0f) return false;
    if (!std::isfinite(box->lo[k] + kTranslationSteps * box->step[k])) return false;
  }
  return true;
}

}  // namespace

// Bound: let w >= 1/2 be the largest component (made positive) and v the other three, each
// decoded within d = kDelta. The decoder takes w' = sqrt(1 - |v'|^2), so
//   |w - w'| = | |v'|^2 - |v|^2 | / (w + w') <= d (2 |v|_1 + 3 d) / (w + w'),
// largest at w = 1/2 where |v|_1 <= sqrt3 sqrt(3/4) = 3/2 and w' >= 1/2 - 3.01 d. The two unit
// quaternions are then at most c = d sqrt(3 + ((3 + 3d) / (1 - 3.01 d))^2) apart, and the
// rotation between them turns 4 asin(c / 2).
double rotationErrorBound() {
  const double d = kDelta;
  const double dw = (3.0 + 3.0 * d) / (1.0 - 3.01 * d);
  const double c = d * std::sqrt(3.0 + dw * dw);
  return 4.0 * std::asin(c / 2.0);
}

uint32_t packRotation(const Quat& q) {
  double c[4] = {q.w(), q.x(), q.y(), q.z()};
  const double norm = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2] + c[3] * c[3]);
  int largest = 0;
  for (int k = 1; k < 4; ++k)
    if (std::abs(c[k]) > std::abs(c[largest])) largest = k;
  const double sign = (c[largest] < 0.0 ? -1.0 : 1.0) / (norm > 0.0 ? norm : 1.0);
  uint32_t code = static_cast<uint32_t>(largest) << (3 * kComponentBits);
  int shift = 2 * kComponentBits;
  for (int k = 0; k < 4; ++k) {
    if (k == largest) continue;
    const double v = std::clamp(c[k] * sign, -kRange, kRange);
    const auto quantised = static_cast<uint32_t>(std::lround((v + kRange) / (2.0 * kRange) * kComponentMax));
    code |= std::min(quantised, kComponentMax) << shift;
    shift -= kComponentBits;
  }
  return code;
}

Quat unpackRotation(uint32_t code) {
  const int largest = static_cast<int>(code >> (3 * kComponentBits));
  double c[4];
  double sum = 0.0;
  int shift = 2 * kComponentBits;
  for (int k = 0; k < 4; ++k) {
    if (k == largest) continue;
    const uint32_t quantised = (code >> shift) & kComponentMask;
    c[k] = static_cast<double>(quantised) / kComponentMax * (2.0 * kRange) - kRange;
    sum += c[k] * c[k];
    shift -= kComponentBits;
  }
  // Codes of real rotations keep sum < 1; a peer's arbitrary code is normalised instead.
  c[largest] = std::sqrt(std::max(0.0, 1.0 - sum));
  Quat q(c[0], c[1], c[2], c[3]);
  q.normalize();
  return q;
}

void encode(const MotionFrame& frame, const std::vector<Vec3>& anchors, std::string* out) {
  const size_t n = std::min(frame.nodes.size(), anchors.size());
  std::vector<Vec3> moved(n);
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  for (size_t i = 0; i < n; ++i) {
    moved[i] = frame.nodes[i].global.apply(anchors[i]);
    lo = i ? lo.cwiseMin(moved[i]) : moved[i];
    hi = i ? hi.cwiseMax(moved[i]) : moved[i];
  }
  out->assign(kHeaderBytes + kNodeBytes * n, '\0');
  Box box;
  for (int k = 0; k < 3; ++k) {
    box.lo[k] = floatDown(lo[k]);
    box.step[k] = floatUp((hi[k] - box.lo[k]) / kTranslationSteps);
    put(out, 4 * k, box.lo[k]);
    put(out, 12 + 4 * k, box.step[k]);
  }
  for (size_t i = 0; i < n; ++i) {
    const size_t at = kHeaderBytes + kNodeBytes * i;
    put(out, at, packRotation(frame.nodes[i].global.q));
    for (int k = 0; k < 3; ++k) {
      const double steps = box.step[k] > 0.0f ? (moved[i][k] - box.lo[k]) / box.step[k] : 0.0;
      put(out, at + 4 + 2 * k, static_cast<uint16_t>(std::clamp(std::lround(steps), 0L, 65535L)));
    }
  }
}

bool decode(const std::string& in, const std::vector<Vec3>& anchors, MotionFrame* out, std::string* error) {
  const size_t n = anchors.size();
  if (in.size() != kHeaderBytes + kNodeBytes * n) {
    *error = "compact frame has " + std::to_string(in.size()) + " bytes, " + std::to_string(n) + " nodes need " +
             std::to_string(kHeaderBytes + kNodeBytes * n);
    return false;
  }
  Box box;
  if (!readBox(in, &box)) {
    *error = "compact frame's box is not finite";
    return false;
  }
  out->nodes.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t at = kHeaderBytes + kNodeBytes * i;
    Rigid& g = out->nodes[i].global;
    g.q = unpackRotation(get<uint32_t>(in, at));
    Vec3 moved;
    for (int k = 0; k < 3; ++k)
      moved[k] = static_cast<double>(box.lo[k]) + get<uint16_t>(in, at + 4 + 2 * k) * static_cast<double>(box.step[k]);
    g.t = moved - g.q * anchors[i];
  }
  return true;
}

double translationErrorBound(const std::string& in) {
  Box box;
  if (!readBox(in, &box)) return 0.0;
  double bound = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double top = std::abs(box.lo[k]) + kTranslationSteps * box.step[k];
    bound = std::max(bound, 0.5 * box.step[k] + 4.0 * std::numeric_limits<double>::epsilon() * top);
  }
  return bound;
}

}  // namespace mhg::wire::compact
