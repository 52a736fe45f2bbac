#include "mhg/splat/sh.h"

#include <algorithm>

#include "gaussian_math.h"

namespace mhg::splat {

Vec3f evalSH(int degree, const float* dc, const float* rest, const Vec3f& dir) {
  const int k = (degree + 1) * (degree + 1) - 1;  // rest coefficients per channel
  float basis[16];
  detail::shBasis<float>(degree, dir, basis);
  Vec3f rgb;
  for (int c = 0; c < 3; ++c) {
    float v = basis[0] * dc[c];
    for (int j = 1; j <= k; ++j) v += basis[j] * rest[c * k + j - 1];
    rgb[c] = std::max(0.0f, v + 0.5f);
  }
  return rgb;
}

}  // namespace mhg::splat
