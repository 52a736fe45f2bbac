#pragma once
// Images as (H, W, 3) float tensors and back.
#include <torch/torch.h>

#include "mhg/splat/rasterizer.h"

namespace mhg::train {

torch::Tensor imageTensor(const Image& image);
// Clamped to [0, 1], alpha 1.
Image toImage(const torch::Tensor& t);
// Where two (H, W, 3) images differ, as an (H, W, 3) heat map: black where equal, through red
// to yellow at a mean absolute difference of 0.25 and above.
torch::Tensor errorHeatmap(const torch::Tensor& a, const torch::Tensor& b);
// (H, W, 3) images joined along `dim` (0: top to bottom, 1: left to right) with `gap` white
// pixels between them; they must agree in the other dimension.
torch::Tensor tile(const std::vector<torch::Tensor>& images, int64_t dim, int64_t gap = 2);

}  // namespace mhg::train
