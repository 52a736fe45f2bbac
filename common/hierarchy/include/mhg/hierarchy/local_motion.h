#pragma once
// Local motion <R, P, T> of one node (paper Sec. 3.1) and what a node network predicts.
#include "mhg/math/rigid.h"

namespace mhg {

// A(y) = P + R (y - P) + T.
struct LocalMotion {
  Quat R = Quat::Identity();
  Vec3 P = Vec3::Zero();
  Vec3 T = Vec3::Zero();

  Rigid toRigid() const { return {R, P - R * P + T}; }
  Vec3 apply(const Vec3& y) const { return P + R * (y - P) + T; }
};

// The raw output of a node's motion network at one point and time (paper Sec. 3.3).
// `center` is P for root and uc nodes, the canonical centre P_C for rc and nc nodes;
// `perturbation` is dP, used by nc nodes only.
struct MotionPrediction {
  Quat R = Quat::Identity();
  Vec3 center = Vec3::Zero();
  Vec3 T = Vec3::Zero();
  Vec3 perturbation = Vec3::Zero();
};

}  // namespace mhg
