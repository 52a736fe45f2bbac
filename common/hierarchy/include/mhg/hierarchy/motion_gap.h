#pragma once
// How far one motion model's frames are from another's over a tree: the measure a fit is
// judged by (a model against the motion it was fitted to) and a served precision is checked
// by (float16 weights against float32).
#include <memory>

#include "mhg/hierarchy/motion_model.h"
#include "mhg/hierarchy/motion_tree.h"

namespace mhg {

struct MotionGap {
  double maxRotationDeg = 0.0;  // per node, local rotation
  double meanRotationDeg = 0.0;
  double maxPosition = 0.0;  // per node, its anchor's global position, relative to the extent
  double meanPosition = 0.0;
};

// `b` against `a` at 101 times over [0, 1], with every control at rest; `extent` is the
// scene's size the positions are relative to.
MotionGap motionGap(const MotionTree& tree, std::shared_ptr<const LocalMotionModel> a,
                    std::shared_ptr<const LocalMotionModel> b, double extent);

}  // namespace mhg
