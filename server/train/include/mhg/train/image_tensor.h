#pragma once
// Images as (H, W, 3) float tensors and back.
#include <torch/torch.h>

#include "mhg/splat/rasterizer.h"

namespace mhg::train {

torch::Tensor imageTensor(const splat::RenderedImage& image);
// Clamped to [0, 1], alpha 1.
splat::RenderedImage toImage(const torch::Tensor& t);

}  // namespace mhg::train
