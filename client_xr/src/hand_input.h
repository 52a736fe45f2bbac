#pragma once
// One frame of a controller, as the VR client's input layer reads it from its actions:
// poses in the STAGE space at the predicted display time, levels, and presses since the
// last frame.
#include <Eigen/Core>

#include "mhg/math/types.h"

namespace mhg::xr {

struct HandPose {
  Quat orientation = Quat::Identity();
  Vec3 position = Vec3::Zero();
  bool valid = false;  // tracked this frame
};

struct HandInput {
  HandPose aim, grip;
  bool select = false;  // trigger held
  bool grab = false;    // squeeze held
  Eigen::Vector2d stick = Eigen::Vector2d::Zero();
  // Pressed since the last frame.
  bool layerUp = false, layerDown = false, freeze = false;
};

enum Hand { kLeft = 0, kRight = 1 };
constexpr int kHands = 2;
const char* handName(int hand);  // "left", "right"

}  // namespace mhg::xr
