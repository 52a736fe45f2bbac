#include "mhg/train/losses.h"

#include <cmath>

namespace mhg::train {

torch::Tensor photometricLoss(const torch::Tensor& render, const torch::Tensor& target, double ssimWeight) {
  const auto l1 = (render - target).abs().mean();
  return (1.0 - ssimWeight) * l1 + ssimWeight * (1.0 - ssim(render, target));
}

double psnr(const torch::Tensor& render, const torch::Tensor& target) {
  const double mse = (render.clamp(0, 1) - target).pow(2).mean().item<double>();
  return mse > 0 ? 10.0 * std::log10(1.0 / mse) : 99.0;
}

}  // namespace mhg::train
