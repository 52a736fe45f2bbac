// SSIM fused into one pass of separable blurs, with its analytic backward. LibTorch's form (a
// depthwise conv2d per statistic and some twenty autograd nodes) ran on one core and cost a
// fifth of a 100x100 training iteration; this is the same sum, zero padding included.
#include <ATen/Parallel.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "mhg/train/losses.h"

namespace mhg::train {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

constexpr int kRadius = 5;  // the 11x11 window of the SSIM paper, sigma 1.5
constexpr double kC1 = 0.01 * 0.01, kC2 = 0.03 * 0.03;

template <typename T>
std::array<T, 2 * kRadius + 1> window() {
  std::array<T, 2 * kRadius + 1> g{};
  double sum = 0;
  for (int k = -kRadius; k <= kRadius; ++k) sum += std::exp(-(k * k) / (2.0 * 1.5 * 1.5));
  for (int k = -kRadius; k <= kRadius; ++k) g[k + kRadius] = T(std::exp(-(k * k) / (2.0 * 1.5 * 1.5)) / sum);
  return g;
}

// Blurs Q interleaved planes of an H x W image (value q of pixel p at p * Q + q) with the
// window, zero padded: rows, then columns. The window is symmetric, so the same blur is its
// own transpose, which the backward uses.
template <typename T, int Q>
std::vector<T> blur(const std::vector<T>& in, int H, int W) {
  const auto g = window<T>();
  std::vector<T> rows(in.size()), out(in.size());
  at::parallel_for(0, H, 16, [&](int64_t y0, int64_t y1) {
    for (int64_t y = y0; y < y1; ++y)
      for (int x = 0; x < W; ++x) {
        T acc[Q] = {};
        for (int k = std::max(-kRadius, -x); k <= std::min(kRadius, W - 1 - x); ++k) {
          const T* p = &in[(y * W + x + k) * Q];
          for (int q = 0; q < Q; ++q) acc[q] += g[k + kRadius] * p[q];
        }
        for (int q = 0; q < Q; ++q) rows[(y * W + x) * Q + q] = acc[q];
      }
  });
  at::parallel_for(0, H, 16, [&](int64_t y0, int64_t y1) {
    for (int64_t y = y0; y < y1; ++y) {
      T* o = &out[y * W * Q];
      for (int k = std::max<int64_t>(-kRadius, -y); k <= std::min<int64_t>(kRadius, H - 1 - y); ++k) {
        const T* r = &rows[(y + k) * W * Q];
        for (int i = 0; i < W * Q; ++i) o[i] += g[k + kRadius] * r[i];
      }
    }
  });
  return out;
}

// Per pixel and channel: the blurred x, y, x^2, y^2, xy (n = H * W * 3 values in and out).
template <typename T>
std::vector<T> moments(const T* x, const T* y, size_t n, int H, int W) {
  std::vector<T> m(5 * n);
  for (size_t i = 0; i < n; ++i) {
    T* v = &m[5 * i];
    v[0] = x[i], v[1] = y[i], v[2] = x[i] * x[i], v[3] = y[i] * y[i], v[4] = x[i] * y[i];
  }
  return blur<T, 3 * 5>(m, H, W);
}

template <typename T>
struct FusedSsim : torch::autograd::Function<FusedSsim<T>> {
  static torch::Tensor forward(AutogradContext* ctx, torch::Tensor a, torch::Tensor b) {
    const torch::Tensor x = a.contiguous(), y = b.contiguous();
    const int H = static_cast<int>(x.size(0)), W = static_cast<int>(x.size(1));
    const size_t n = static_cast<size_t>(x.numel());
    std::vector<T> m = moments(x.data_ptr<T>(), y.data_ptr<T>(), n, H, W);
    double sum = 0;
    for (size_t i = 0; i < n; ++i) {
      const T* v = &m[5 * i];
      const double mx = v[0], my = v[1];
      sum += ((2 * mx * my + kC1) * (2 * (v[4] - mx * my) + kC2)) /
             ((mx * mx + my * my + kC1) * (v[2] - mx * mx + v[3] - my * my + kC2));
    }
    ctx->save_for_backward({x, y});
    // The backward needs the same moments: keep them rather than blur again.
    ctx->saved_data["moments"] = torch::from_blob(m.data(), {static_cast<int64_t>(m.size())}, x.options()).clone();
    return torch::tensor(sum / static_cast<double>(n), x.options());
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const torch::Tensor x = ctx->get_saved_variables()[0], y = ctx->get_saved_variables()[1];
    const int H = static_cast<int>(x.size(0)), W = static_cast<int>(x.size(1));
    const size_t n = static_cast<size_t>(x.numel());
    const T* px = x.data_ptr<T>();
    const T* py = y.data_ptr<T>();
    const torch::Tensor saved = ctx->saved_data["moments"].toTensor();
    const T* m = saved.data_ptr<T>();
    // dS/d(blurred x), dS/d(blurred x^2), dS/d(blurred xy) per pixel, times dL/d(mean S).
    const double scale = grads[0].item<double>() / static_cast<double>(n);
    std::vector<T> d(3 * n);
    for (size_t i = 0; i < n; ++i) {
      const T* v = &m[5 * i];
      const double mx = v[0], my = v[1];
      const double a1 = 2 * mx * my + kC1, a2 = 2 * (v[4] - mx * my) + kC2;
      const double b1 = mx * mx + my * my + kC1, b2 = v[2] - mx * mx + v[3] - my * my + kC2;
      const double s = a1 * a2 / (b1 * b2);
      const double dSxx = -s / b2, dSxy = 2 * a1 / (b1 * b2);
      const double dMx = 2 * my * a2 / (b1 * b2) - 2 * mx * s / b1;
      d[3 * i] = T(scale * (dMx - 2 * mx * dSxx - my * dSxy));
      d[3 * i + 1] = T(scale * dSxx);
      d[3 * i + 2] = T(scale * dSxy);
    }
    const std::vector<T> bd = blur<T, 3 * 3>(d, H, W);
    torch::Tensor dx = torch::empty_like(x);
    T* out = dx.data_ptr<T>();
    for (size_t i = 0; i < n; ++i) out[i] = bd[3 * i] + 2 * px[i] * bd[3 * i + 1] + py[i] * bd[3 * i + 2];
    return {dx, torch::Tensor()};
  }
};

}  // namespace

torch::Tensor ssim(const torch::Tensor& a, const torch::Tensor& b) {
  if (a.dim() != 3 || a.size(2) != 3 || a.sizes() != b.sizes())
    throw std::invalid_argument("ssim: images must both be (H, W, 3)");
  if (!a.device().is_cpu() || !b.device().is_cpu())
    throw std::invalid_argument("ssim: no backend for device " + a.device().str());
  const torch::Tensor target = b.detach().to(a.scalar_type());
  if (a.scalar_type() == torch::kFloat64) return FusedSsim<double>::apply(a, target);
  if (a.scalar_type() == torch::kFloat32) return FusedSsim<float>::apply(a, target);
  throw std::invalid_argument("ssim: images must be float32 or float64");
}

}  // namespace mhg::train
