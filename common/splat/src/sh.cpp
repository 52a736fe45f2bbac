#include "mhg/splat/sh.h"

namespace mhg::splat {
namespace {
constexpr float C0 = 0.28209479177387814f;
constexpr float C1 = 0.4886025119029199f;
constexpr float C2[5] = {1.0925484305920792f, -1.0925484305920792f, 0.31539156525252005f, -1.0925484305920792f,
                         0.5462742152960396f};
constexpr float C3[7] = {-0.5900435899266435f, 2.890611442640554f, -0.4570457994644658f, 0.3731763325901154f,
                         -0.4570457994644658f, 1.445305721320277f, -0.5900435899266435f};
}  // namespace

Vec3f evalSH(int degree, const float* dc, const float* rest, const Vec3f& dir) {
  const int k = (degree + 1) * (degree + 1) - 1;  // rest coefficients per channel
  float basis[16];
  basis[0] = C0;
  const float x = dir.x(), y = dir.y(), z = dir.z();
  if (degree > 0) {
    basis[1] = -C1 * y;
    basis[2] = C1 * z;
    basis[3] = -C1 * x;
  }
  if (degree > 1) {
    const float xx = x * x, yy = y * y, zz = z * z, xy = x * y, yz = y * z, xz = x * z;
    basis[4] = C2[0] * xy;
    basis[5] = C2[1] * yz;
    basis[6] = C2[2] * (2.0f * zz - xx - yy);
    basis[7] = C2[3] * xz;
    basis[8] = C2[4] * (xx - yy);
    if (degree > 2) {
      basis[9] = C3[0] * y * (3.0f * xx - yy);
      basis[10] = C3[1] * xy * z;
      basis[11] = C3[2] * y * (4.0f * zz - xx - yy);
      basis[12] = C3[3] * z * (2.0f * zz - 3.0f * xx - 3.0f * yy);
      basis[13] = C3[4] * x * (4.0f * zz - xx - yy);
      basis[14] = C3[5] * z * (xx - yy);
      basis[15] = C3[6] * x * (xx - 3.0f * yy);
    }
  }
  Vec3f rgb;
  for (int c = 0; c < 3; ++c) {
    float v = basis[0] * dc[c];
    for (int j = 1; j <= k; ++j) v += basis[j] * rest[c * k + j - 1];
    rgb[c] = std::max(0.0f, v + 0.5f);
  }
  return rgb;
}

}  // namespace mhg::splat
