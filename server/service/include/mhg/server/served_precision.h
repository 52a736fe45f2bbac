#pragma once
// The precision a scene's node networks are served in. Float32 is the reference (training
// and fitting run in it); float16 weights, the server's default, halve the bytes a motion step
// streams, the step's bound (1024 nodes 2x faster), at an error the server measures before it
// serves them: the served motion against float32's over the whole tree (mhg::motionGap),
// accepted only within a PrecisionBound, else the scene is served in float32 and the log
// says why. `--weights float32` serves the trained weights exactly.
#include <memory>
#include <string>

#include "mhg/hierarchy/motion_gap.h"
#include "mhg/hierarchy/motion_tree.h"
#include "mhg/hierarchy/node_network.h"

namespace mhg::server {

// How far float16's motion may be from float32's: within the compact wire encoding's rotation
// bound (4.8e-3 rad, 0.28 degrees), and a thousandth of the scene's size (a third of a pixel
// where the scene fills a 1000-pixel view). The built-in scenes' fitted networks come to
// 0.03-0.15 degrees and 3e-4: a twentieth of the fits' own error against the true motion.
struct PrecisionBound {
  double rotationDeg = 0.25;
  double position = 1e-3;  // of the scene's extent
};

struct ServedPrecision {
  std::shared_ptr<const NetworkBank> networks;  // what to serve
  MotionGap gap;                                // float16 against float32 (zero when float32 was asked for)
  std::string summary;                          // one line for the log: what is served, and why
};

// `floats` served in `requested` precision where its bound holds and the CPU widens float16
// in hardware (mhg::wideSimd); `tree` is the scene's.
ServedPrecision choosePrecision(const MotionTree& tree, std::shared_ptr<const NetworkBank> floats,
                                WeightPrecision requested, const PrecisionBound& bound = {});

// "float16" or "float32" to a precision; false for anything else.
bool parsePrecision(const std::string& name, WeightPrecision* out);

}  // namespace mhg::server
