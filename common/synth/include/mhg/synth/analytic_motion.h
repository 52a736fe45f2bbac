#pragma once
// Closed-form local motion for built-in scenes: per node a joint angle
// bias + rate*tau + amp*sin(2 pi (freq*tau + phase)) about a fixed axis, a translation
// (oscillating or ballistic) and, for nc nodes, an oscillating rotation-centre perturbation.
#include <vector>

#include "mhg/hierarchy/motion_model.h"

namespace mhg::synth {

struct JointMotion {
  Vec3 axis = Vec3::UnitZ();
  double bias = 0.0, rate = 0.0, amplitude = 0.0, frequency = 1.0, phase = 0.0;
  Vec3 center = Vec3::Zero();  // P (root, uc) or P_C (rc, nc)
  Vec3 transAmplitude = Vec3::Zero();  // T = transAmplitude * sin(2 pi (freq tau + phase))
  Vec3 velocity = Vec3::Zero();        // plus velocity * tau + 0.5 * gravity * tau^2
  Vec3 gravity = Vec3::Zero();
  Vec3 perturbation = Vec3::Zero();  // dP = perturbation * sin(4 pi (freq tau + phase))

  MotionPrediction at(double tau) const;
};

class AnalyticMotion : public LocalMotionModel {
 public:
  explicit AnalyticMotion(std::vector<JointMotion> joints) : joints_(std::move(joints)) {}
  MotionPrediction predict(int node, const Vec3&, double tau) const override { return joints_[node].at(tau); }
  const std::vector<JointMotion>& joints() const { return joints_; }

 private:
  std::vector<JointMotion> joints_;
};

}  // namespace mhg::synth
