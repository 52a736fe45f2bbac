#pragma once
// SSIM as 3DGS writes it in PyTorch: a depthwise conv2d per statistic (11x11 window, sigma
// 1.5, zero padded), differentiated by autograd. The oracle and the baseline of the fused
// mhg::train::ssim, on (H, W, 3) tensors.
#include <torch/torch.h>

namespace mhg::test {

inline torch::Tensor convSsim(const torch::Tensor& a, const torch::Tensor& b) {
  const auto x = a.permute({2, 0, 1}).unsqueeze(0), y = b.permute({2, 0, 1}).unsqueeze(0);
  auto t = torch::arange(11, a.options().requires_grad(false)) - 5;
  auto g = torch::exp(-(t * t) / (2.0 * 1.5 * 1.5));
  g = g / g.sum();
  const auto w = torch::outer(g, g).expand({3, 1, 11, 11}).contiguous();
  namespace F = torch::nn::functional;
  auto conv = [&](const torch::Tensor& v) { return F::conv2d(v, w, F::Conv2dFuncOptions().padding(5).groups(3)); };
  const auto muX = conv(x), muY = conv(y);
  const auto sXX = conv(x * x) - muX * muX, sYY = conv(y * y) - muY * muY, sXY = conv(x * y) - muX * muY;
  const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
  return (((2 * muX * muY + c1) * (2 * sXY + c2)) / ((muX * muX + muY * muY + c1) * (sXX + sYY + c2))).mean();
}

}  // namespace mhg::test
