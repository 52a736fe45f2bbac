#include "mhg/train/evaluation.h"

#include "mhg/train/image_tensor.h"
#include "mhg/train/losses.h"

namespace mhg::train {

SplitScore evaluateRenders(const dataset::Split& split, const Vec3f& background,
                           const std::function<torch::Tensor(const dataset::View&)>& render,
                           const std::function<void(size_t, const torch::Tensor&)>& onView) {
  torch::NoGradGuard guard;
  SplitScore s;
  for (size_t k = 0; k < split.views.size(); ++k) {
    const dataset::View& v = split.views[k];
    const torch::Tensor pred = render(v).clamp(0, 1);
    const torch::Tensor gt = imageTensor(v.image);
    s.viewPsnr.push_back(psnr(pred, gt));
    s.viewSsim.push_back(ssim(pred, gt).item<double>());
    const double n = static_cast<double>(split.views.size());
    s.psnr += s.viewPsnr.back() / n;
    s.ssim += s.viewSsim.back() / n;
    const EdgeSplit e = edgeSplit(pred, gt, silhouetteBand(gt, background));
    s.psnrOffBand += e.psnrOffBand / n;
    s.bandShare += e.bandShare / n;
    s.bandPixels += e.bandPixels / n;
    if (onView) onView(k, pred);
  }
  return s;
}

SplitScore evaluate(const DeformModel& model, const dataset::Split& split, const Vec3f& background,
                    const std::function<void(size_t, const torch::Tensor&)>& onView) {
  RasterOptions options;
  options.background = background;
  options.lowPass = static_cast<float>(model.profile.lowPass);
  return evaluateRenders(
      split, background, [&](const dataset::View& v) { return rasterize(model.at(v.time), v.camera, options); }, onView);
}

}  // namespace mhg::train
