#pragma once
// Where the scene stands in the room: the viewer's placement of scene coordinates (z up, as
// D-NeRF and the built-in scenes are) in the OpenXR STAGE space (metres, y up, -z ahead).
// stage = position + scale * rotation * scene. A view transform, not an edit: it changes
// what this headset sees, never the served motion.
#include "mhg/math/rigid.h"

namespace mhg::xr {

struct StageView {
  Quat rotation = Quat::Identity();  // includes the z-up to y-up turn
  Vec3 position = Vec3::Zero();
  double scale = 1.0;  // metres per scene unit

  // The scene box [lo, hi] upright, `size` metres across its largest side, its centre at
  // `centre` (by default 0.8 m in front of a standing viewer, a little below the eyes).
  static StageView fitting(const Vec3& lo, const Vec3& hi, double size = 0.6,
                           const Vec3& centre = Vec3(0.0, 1.4, -0.8));

  Vec3 toStage(const Vec3& scene) const { return position + scale * (rotation * scene); }
  Vec3 toScene(const Vec3& stage) const { return rotation.conjugate() * (stage - position) / scale; }
  // A displacement or a rotation (stage to scene); rotations do not scale.
  Vec3 vectorToScene(const Vec3& stage) const { return rotation.conjugate() * stage / scale; }
  Quat rotationToScene(const Quat& stage) const { return rotation.conjugate() * stage * rotation; }
  // A pose in the stage (an eye, a hand) as a pose in the scene.
  Rigid poseToScene(const Quat& q, const Vec3& p) const { return {rotation.conjugate() * q, toScene(p)}; }
};

// The two-hand grab: holding both grips moves, turns (about the vertical) and scales the
// scene as if it were held by the two hands; begin() when both grips close.
class TwoHandGrab {
 public:
  void begin(const StageView& view, const Vec3& left, const Vec3& right);
  // The view for the hands now: scaled by the ratio of their distances (0.05 to 20 times).
  StageView update(const Vec3& left, const Vec3& right) const;

 private:
  StageView start_;
  Vec3 left0_, right0_;
};

}  // namespace mhg::xr
