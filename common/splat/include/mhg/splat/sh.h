#pragma once
// Real spherical harmonics up to degree 3 as the INRIA 3DGS rasterizer evaluates them.
#include "mhg/math/types.h"

namespace mhg::splat {

// Colour for view direction `dir` (unit, from the camera to the Gaussian): coefficient k of
// channel c is dc[c] for k = 0 and rest[c * (K - 1) + k - 1] otherwise (channel-major, K =
// (degree+1)^2); the result is 0.5 + sum, clamped below at 0.
Vec3f evalSH(int degree, const float* dc, const float* rest, const Vec3f& dir);

}  // namespace mhg::splat
