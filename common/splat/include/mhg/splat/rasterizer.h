#pragma once
// The CPU reference rasterizer: the INRIA 3DGS forward pass (EWA projection with the 1.3x
// frustum clamp and 0.3 px^2 low-pass by default, SH up to degree 3, 16x16 tiles with depth-sorted lists,
// front-to-back compositing with the 0.99 alpha clamp, 1/255 skip and 1e-4 stop), on all
// cores. The golden reference for the GPU renderer and the base of the trainer's forward.
#include <cstdint>
#include <vector>

#include "mhg/math/rigid.h"
#include "mhg/scene/gaussian_cloud.h"
#include "mhg/imaging/camera.h"
#include "mhg/imaging/image.h"

namespace mhg::splat {

constexpr int kTileSize = 16;
constexpr float kLowPass = 0.3f;        // px^2 added to the 2D covariance diagonal (INRIA)
constexpr float kFrustumClamp = 1.3f;   // of tan(fov/2), before the Jacobian
constexpr float kNearPlane = 0.2f;      // Gaussians nearer than this are culled
constexpr float kMaxAlpha = 0.99f;
constexpr float kMinAlpha = 1.0f / 255.0f;
constexpr float kMinTransmittance = 1e-4f;

struct RenderOptions {
  Vec3f background = Vec3f::Zero();
  float lowPass = kLowPass;  // a model trained with another low-pass is scored with its own
  int threads = 0;       // 0: one per hardware thread
  bool depth = false;    // fill Image::depth
  bool nodeIds = false;  // fill Image::nodeId
};

// Renders `cloud` seen by `camera`. With `nodeTransforms` (one per node), every Gaussian is
// first moved by its node's global transform: x -> R x + t, rotation -> R r.
Image render(const GaussianCloud& cloud, const Camera& camera, const RenderOptions& options,
             const std::vector<Rigid>* nodeTransforms = nullptr);

}  // namespace mhg::splat
