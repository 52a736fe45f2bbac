#include "mhg/synth/analytic_motion.h"

#include <cmath>

#include "mhg/math/so3.h"

namespace mhg::synth {

MotionPrediction JointMotion::at(double tau) const {
  constexpr double kTwoPi = 6.283185307179586;
  const double phaseAngle = kTwoPi * (frequency * tau + phase);
  MotionPrediction p;
  p.R = so3::exp(axis * (bias + rate * tau + amplitude * std::sin(phaseAngle)));
  p.center = center;
  p.T = transAmplitude * std::sin(phaseAngle) + velocity * tau + 0.5 * gravity * tau * tau;
  p.perturbation = perturbation * std::sin(2.0 * phaseAngle);
  return p;
}

}  // namespace mhg::synth
