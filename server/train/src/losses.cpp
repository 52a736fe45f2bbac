#include "mhg/train/losses.h"

namespace mhg::train {
namespace {

// The 11x11 Gaussian window (sigma 1.5) of the SSIM paper, as a depthwise conv kernel.
torch::Tensor window(int channels, const torch::TensorOptions& options) {
  const int size = 11;
  auto x = torch::arange(size, options) - (size / 2);
  auto g = torch::exp(-(x * x) / (2.0 * 1.5 * 1.5));
  g = g / g.sum();
  return torch::outer(g, g).expand({channels, 1, size, size}).contiguous();
}

}  // namespace

torch::Tensor ssim(const torch::Tensor& a, const torch::Tensor& b) {
  // (H, W, 3) -> (1, 3, H, W)
  const auto x = a.permute({2, 0, 1}).unsqueeze(0), y = b.permute({2, 0, 1}).unsqueeze(0);
  const auto w = window(3, a.options().requires_grad(false));
  namespace F = torch::nn::functional;
  auto conv = [&](const torch::Tensor& t) { return F::conv2d(t, w, F::Conv2dFuncOptions().padding(5).groups(3)); };
  const auto muX = conv(x), muY = conv(y);
  const auto muXX = muX * muX, muYY = muY * muY, muXY = muX * muY;
  const auto sXX = conv(x * x) - muXX, sYY = conv(y * y) - muYY, sXY = conv(x * y) - muXY;
  const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
  const auto map = ((2 * muXY + c1) * (2 * sXY + c2)) / ((muXX + muYY + c1) * (sXX + sYY + c2));
  return map.mean();
}

torch::Tensor photometricLoss(const torch::Tensor& render, const torch::Tensor& target, double ssimWeight) {
  const auto l1 = (render - target).abs().mean();
  return (1.0 - ssimWeight) * l1 + ssimWeight * (1.0 - ssim(render, target));
}

double psnr(const torch::Tensor& render, const torch::Tensor& target) {
  const double mse = (render.clamp(0, 1) - target).pow(2).mean().item<double>();
  return mse > 0 ? 10.0 * std::log10(1.0 / mse) : 99.0;
}

}  // namespace mhg::train
