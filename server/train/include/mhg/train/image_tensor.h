#pragma once
// Images as (H, W, 3) float tensors and back.
#include <torch/torch.h>

#include "mhg/splat/rasterizer.h"

namespace mhg::train {

torch::Tensor imageTensor(const splat::RenderedImage& image);
// Clamped to [0, 1], alpha 1.
splat::RenderedImage toImage(const torch::Tensor& t);
// Where two (H, W, 3) images differ, as an (H, W, 3) heat map: black where equal, through red
// to yellow at a mean absolute difference of 0.25 and above.
torch::Tensor errorHeatmap(const torch::Tensor& a, const torch::Tensor& b);

}  // namespace mhg::train
