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

namespace {

// (H, W) bool: pixels that differ from the background at all (by half an 8-bit step).
torch::Tensor objectPixels(const torch::Tensor& target, const Vec3f& background) {
  const torch::Tensor bg = torch::tensor({background.x(), background.y(), background.z()});
  return std::get<0>((target - bg).abs().max(-1)) > 0.5 / 255;
}

}  // namespace

torch::Tensor silhouetteBand(const torch::Tensor& target, const Vec3f& background) {
  torch::NoGradGuard guard;
  const torch::Tensor object = objectPixels(target, background);
  auto dilate = [](const torch::Tensor& m) {
    return torch::max_pool2d(m.to(torch::kFloat32).unsqueeze(0).unsqueeze(0), 3, 1, 1).squeeze(0).squeeze(0) > 0.5;
  };
  return dilate(object) & dilate(~object);
}

BackgroundMasks backgroundMasks(const torch::Tensor& target, const Vec3f& background) {
  torch::NoGradGuard guard;
  const torch::Tensor band = silhouetteBand(target, background).unsqueeze(-1);
  return {band, ~objectPixels(target, background).unsqueeze(-1) & ~band};
}

torch::Tensor recomposited(const torch::Tensor& target, const BackgroundMasks& masks, const Vec3f& colour,
                           const torch::Tensor& render) {
  const torch::Tensor c = torch::tensor({colour.x(), colour.y(), colour.z()}, target.options());
  return torch::where(masks.band, render.detach(), torch::where(masks.background, c.expand_as(target), target));
}

EdgeSplit edgeSplit(const torch::Tensor& render, const torch::Tensor& target, const torch::Tensor& band) {
  torch::NoGradGuard guard;
  const torch::Tensor err = (render.clamp(0, 1) - target).pow(2).sum(-1);
  const double total = err.sum().item<double>();
  const double onBand = err.masked_select(band).sum().item<double>();
  const int64_t pixels = band.numel(), bandCount = band.sum().item<int64_t>();
  EdgeSplit e;
  e.bandPixels = pixels ? static_cast<double>(bandCount) / pixels : 0.0;
  e.bandShare = total > 0 ? onBand / total : 0.0;
  const int64_t off = pixels - bandCount;
  const double mse = off ? (total - onBand) / (3.0 * off) : 0.0;
  e.psnrOffBand = mse > 0 ? 10.0 * std::log10(1.0 / mse) : 99.0;
  return e;
}

}  // namespace mhg::train
