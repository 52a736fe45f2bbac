#pragma once
#include "mhg/hierarchy/local_motion.h"

namespace mhg {

// Where local motion comes from: learned node networks (NetworkBank) or, for built-in
// scenes, their analytic ground truth. The engine only asks for predictions.
class LocalMotionModel {
 public:
  virtual ~LocalMotionModel() = default;
  // Prediction of `node` at node time tau for input point x: the canonical point for root
  // and uc nodes, the point moved by the as-learned parent chain for rc and nc nodes.
  virtual MotionPrediction predict(int node, const Vec3& x, double tau) const = 0;
};

}  // namespace mhg
