#pragma once
// The 3DGS maths both rasterizers run: the SH basis and the EWA projection of one Gaussian.
// The reference rasterizer calls them in double, the differentiable one in its scalar type
// (its backward reads the intermediates kept here), so the golden reference and what training
// optimises are one formula.
#include <algorithm>
#include <cmath>

#include "mhg/imaging/camera.h"
#include "mhg/splat/rasterizer.h"

namespace mhg::splat::detail {

template <typename T>
using V3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using V4 = Eigen::Matrix<T, 4, 1>;
template <typename T>
using M3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using M23 = Eigen::Matrix<T, 2, 3>;
template <typename T>
using M2 = Eigen::Matrix<T, 2, 2>;

// Real spherical harmonics up to degree 3 in INRIA's sign convention.
constexpr double kShC0 = 0.28209479177387814, kShC1 = 0.4886025119029199;
constexpr double kShC2[5] = {1.0925484305920792, -1.0925484305920792, 0.31539156525252005, -1.0925484305920792,
                             0.5462742152960396};
constexpr double kShC3[7] = {-0.5900435899266435, 2.890611442640554, -0.4570457994644658, 0.3731763325901154,
                             -0.4570457994644658, 1.445305721320277, -0.5900435899266435};

// The (degree+1)^2 basis values for a unit direction; with `grad`, their derivatives along
// x, y, z too.
template <typename T>
inline void shBasis(int degree, const V3<T>& d, T* b, V3<T>* grad = nullptr) {
  const T x = d.x(), y = d.y(), z = d.z();
  b[0] = T(kShC0);
  if (grad) grad[0].setZero();
  if (degree < 1) return;
  b[1] = T(-kShC1) * y;
  b[2] = T(kShC1) * z;
  b[3] = T(-kShC1) * x;
  if (grad) {
    grad[1] = V3<T>(0, T(-kShC1), 0);
    grad[2] = V3<T>(0, 0, T(kShC1));
    grad[3] = V3<T>(T(-kShC1), 0, 0);
  }
  if (degree < 2) return;
  const T xx = x * x, yy = y * y, zz = z * z;
  b[4] = T(kShC2[0]) * x * y;
  b[5] = T(kShC2[1]) * y * z;
  b[6] = T(kShC2[2]) * (2 * zz - xx - yy);
  b[7] = T(kShC2[3]) * x * z;
  b[8] = T(kShC2[4]) * (xx - yy);
  if (grad) {
    grad[4] = T(kShC2[0]) * V3<T>(y, x, 0);
    grad[5] = T(kShC2[1]) * V3<T>(0, z, y);
    grad[6] = T(kShC2[2]) * V3<T>(-2 * x, -2 * y, 4 * z);
    grad[7] = T(kShC2[3]) * V3<T>(z, 0, x);
    grad[8] = T(kShC2[4]) * V3<T>(2 * x, -2 * y, 0);
  }
  if (degree < 3) return;
  b[9] = T(kShC3[0]) * y * (3 * xx - yy);
  b[10] = T(kShC3[1]) * x * y * z;
  b[11] = T(kShC3[2]) * y * (4 * zz - xx - yy);
  b[12] = T(kShC3[3]) * z * (2 * zz - 3 * xx - 3 * yy);
  b[13] = T(kShC3[4]) * x * (4 * zz - xx - yy);
  b[14] = T(kShC3[5]) * z * (xx - yy);
  b[15] = T(kShC3[6]) * x * (xx - 3 * yy);
  if (grad) {
    grad[9] = T(kShC3[0]) * V3<T>(6 * x * y, 3 * xx - 3 * yy, 0);
    grad[10] = T(kShC3[1]) * V3<T>(y * z, x * z, x * y);
    grad[11] = T(kShC3[2]) * V3<T>(-2 * x * y, 4 * zz - xx - 3 * yy, 8 * y * z);
    grad[12] = T(kShC3[3]) * V3<T>(-6 * x * z, -6 * y * z, 6 * zz - 3 * xx - 3 * yy);
    grad[13] = T(kShC3[4]) * V3<T>(4 * zz - 3 * xx - yy, -2 * x * y, 8 * x * z);
    grad[14] = T(kShC3[5]) * V3<T>(2 * x * z, -2 * y * z, xx - yy);
    grad[15] = T(kShC3[6]) * V3<T>(3 * xx - 3 * yy, -6 * x * y, 0);
  }
}

template <typename T>
inline M3<T> quatToMatrix(const V4<T>& q) {  // w x y z, unit
  const T r = q[0], x = q[1], y = q[2], z = q[3];
  M3<T> R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - r * z), 2 * (x * z + r * y),  //
      2 * (x * y + r * z), 1 - 2 * (x * x + z * z), 2 * (y * z - r * x),   //
      2 * (x * z - r * y), 2 * (y * z + r * x), 1 - 2 * (x * x + y * y);
  return R;
}

// The EWA projection of one Gaussian and what its backward needs.
template <typename T>
struct Ewa {
  bool valid = false;  // false: behind the near plane or a degenerate footprint
  M3<T> R, M, sigma;   // rotation, R S, and the 3D covariance M M^T
  M23<T> J, Tm;        // the clamped Jacobian, and J W
  bool clampX = false, clampY = false;
  T a = 0, b = 0, c = 0, det = 0;  // 2D covariance with the low-pass, and its determinant
  T meanX = 0, meanY = 0;          // pixel coordinates of the mean (pixel centres at i + 0.5)
  T radius = 0;                    // 3 sigma of the larger axis, in whole pixels
};

// `v`: the mean in camera space; `q`: the unit rotation (w x y z); `s`: the scales. Sigma =
// R S S^T R^T, then J W Sigma W^T J^T with the view direction clamped to 1.3x the half field
// of view, plus the low-pass on the diagonal.
template <typename T>
inline Ewa<T> ewa(const V3<T>& v, const V4<T>& q, const V3<T>& s, const Camera& cam, T lowPass) {
  Ewa<T> e;
  if (!(v.z() > T(kNearPlane))) return e;
  e.R = quatToMatrix(q);
  e.M = e.R * s.asDiagonal();
  e.sigma = e.M * e.M.transpose();
  const T vz = v.z();
  // 1.3x the half field of view about the frustum's centre (the view axis when centred).
  const T limX = T(kFrustumClamp * cam.tanHalfFovX()), limY = T(kFrustumClamp * cam.tanHalfFovY());
  const T midX = T(cam.frustumCentreX()), midY = T(cam.frustumCentreY());
  const T rx = v.x() / vz, ry = v.y() / vz;
  e.clampX = rx < midX - limX || rx > midX + limX;
  e.clampY = ry < midY - limY || ry > midY + limY;
  const T tx = std::clamp(rx, midX - limX, midX + limX) * vz, ty = std::clamp(ry, midY - limY, midY + limY) * vz;
  const T fx = T(cam.fx), fy = T(cam.fy);
  e.J << fx / vz, 0, -fx * tx / (vz * vz), 0, fy / vz, -fy * ty / (vz * vz);
  e.Tm = e.J * cam.R.cast<T>();
  const M2<T> cov = e.Tm * e.sigma * e.Tm.transpose();
  e.a = cov(0, 0) + lowPass;
  e.b = cov(0, 1);
  e.c = cov(1, 1) + lowPass;
  e.det = e.a * e.c - e.b * e.b;
  if (!(e.det > T(0))) return e;
  const T mid = T(0.5) * (e.a + e.c);
  const T lambda = mid + std::sqrt(std::max(T(0.1), mid * mid - e.det));
  e.radius = std::ceil(3 * std::sqrt(lambda));
  e.meanX = fx * v.x() / vz + T(cam.cx);
  e.meanY = fy * v.y() / vz + T(cam.cy);
  e.valid = true;
  return e;
}

}  // namespace mhg::splat::detail
