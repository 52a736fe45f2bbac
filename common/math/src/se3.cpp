#include "mhg/math/se3.h"

#include <cmath>

#include "mhg/math/so3.h"

namespace mhg::se3 {
namespace {

Mat3 hat(const Vec3& w) {
  Mat3 W;
  W << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return W;
}

}  // namespace

Rigid exp(const Vec6& xi) {
  const Vec3 w = xi.head<3>(), v = xi.tail<3>();
  const double theta2 = w.squaredNorm(), theta = std::sqrt(theta2);
  // V = I + a W + b W^2 with a = (1 - cos)/theta^2, b = (theta - sin)/theta^3.
  double a, b;
  if (theta < 1e-4) {
    a = 0.5 - theta2 / 24.0;
    b = 1.0 / 6.0 - theta2 / 120.0;
  } else {
    a = (1.0 - std::cos(theta)) / theta2;
    b = (theta - std::sin(theta)) / (theta2 * theta);
  }
  const Mat3 W = hat(w);
  const Mat3 V = Mat3::Identity() + a * W + b * W * W;
  return {so3::exp(w), V * v};
}

Vec6 log(const Rigid& g) {
  const Vec3 w = so3::log(g.q);
  const double theta2 = w.squaredNorm(), theta = std::sqrt(theta2);
  // V^-1 = I - W/2 + c W^2 with c = (1 - (theta/2) cot(theta/2)) / theta^2; the half-angle
  // form stays finite up to pi.
  double c;
  if (theta < 1e-4) {
    c = 1.0 / 12.0 + theta2 / 720.0;
  } else {
    const double half = 0.5 * theta;
    c = (1.0 - half * std::cos(half) / std::sin(half)) / theta2;
  }
  const Mat3 W = hat(w);
  const Mat3 Vinv = Mat3::Identity() - 0.5 * W + c * W * W;
  Vec6 xi;
  xi << w, Vinv * g.t;
  return xi;
}

}  // namespace mhg::se3
