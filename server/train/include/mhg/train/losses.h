#pragma once
// Image losses and metrics of the 3DGS family, on (H, W, 3) tensors in [0, 1].
#include <torch/torch.h>

namespace mhg::train {

// Mean SSIM with the 11x11, sigma 1.5 Gaussian window (zero padded, as 3DGS computes it), on
// the CPU; differentiable in `a` (the render), `b` is the target.
torch::Tensor ssim(const torch::Tensor& a, const torch::Tensor& b);
// (1 - w) L1 + w (1 - SSIM); w = 0.2 is "L1 + 0.2 D-SSIM" of 3DGS and DGS.
torch::Tensor photometricLoss(const torch::Tensor& render, const torch::Tensor& target, double ssimWeight = 0.2);
double psnr(const torch::Tensor& render, const torch::Tensor& target);

}  // namespace mhg::train
