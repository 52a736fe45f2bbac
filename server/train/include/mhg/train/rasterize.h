#pragma once
// The differentiable splat rasterizer as a LibTorch autograd function. Tensors in, an image
// tensor out; backward fills the inputs' gradients, including the screen-space means that
// densification reads. Device-neutral: the work goes to a backend chosen by the tensors'
// device (CPU here: common/splat's DifferentiableRasterizer); a CUDA backend can be added
// without touching callers.
#include <torch/torch.h>

#include <memory>

#include "mhg/math/types.h"
#include "mhg/imaging/camera.h"
#include "mhg/splat/rasterizer.h"

namespace mhg::train {

struct GaussianTensors {
  torch::Tensor means;      // (N, 3)
  torch::Tensor scales;     // (N, 3), linear
  torch::Tensor rotations;  // (N, 4), w x y z, any norm
  torch::Tensor opacities;  // (N, 1), in (0, 1)
  torch::Tensor sh;         // (N, K, 3), K = (degree + 1)^2
};

// Per render, beside the image: which Gaussians reached a pixel, and a (N, 2) zero tensor
// whose .grad() after backward is dL/d(screen-space mean), in pixels.
struct RenderAux {
  torch::Tensor means2D;
  torch::Tensor visible;  // (N,) bool
  torch::Tensor alpha;    // (H, W)
};

struct RasterOptions {
  Vec3f background = Vec3f::Zero();
  float lowPass = splat::kLowPass;  // px^2 added to each projected covariance
  int threads = 0;       // 0: LibTorch's thread count
};

// Renders (H, W, 3) over the background. Float32 or float64 tensors, all on one device.
torch::Tensor rasterize(const GaussianTensors& g, const Camera& camera, const RasterOptions& options = {},
                        RenderAux* aux = nullptr);

}  // namespace mhg::train
