#include "mhg/math/so3.h"

#include <cmath>

namespace mhg::so3 {

Quat exp(const Vec3& w) {
  const double theta2 = w.squaredNorm();
  const double theta = std::sqrt(theta2);
  // sin(theta/2)/theta and cos(theta/2); Taylor series where the ratio loses precision.
  double k, c;
  if (theta < 1e-4) {
    k = 0.5 - theta2 / 48.0;
    c = 1.0 - theta2 / 8.0;
  } else {
    k = std::sin(0.5 * theta) / theta;
    c = std::cos(0.5 * theta);
  }
  return Quat(c, k * w.x(), k * w.y(), k * w.z());
}

Vec3 log(const Quat& qIn) {
  Quat q = canonical(qIn.normalized());
  const Vec3 v = q.vec();
  const double s = v.norm();
  const double w = q.w();
  // theta = 2 atan2(s, w) is well conditioned everywhere; only theta/s needs a series at 0.
  if (s < 1e-8) {
    return (2.0 / w) * (1.0 - s * s / (3.0 * w * w)) * v;
  }
  const double theta = 2.0 * std::atan2(s, w);
  return (theta / s) * v;
}

Vec3 log(const Mat3& R) { return log(Quat(R)); }

Quat power(const Quat& q, double s) { return exp(s * log(q)); }

double angleBetween(const Quat& a, const Quat& b) { return log(a.conjugate() * b).norm(); }

Quat canonical(const Quat& q) {
  if (q.w() < 0.0) return Quat(-q.w(), -q.x(), -q.y(), -q.z());
  return q;
}

}  // namespace mhg::so3
