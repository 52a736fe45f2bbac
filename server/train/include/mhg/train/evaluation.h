#pragma once
// Scoring a model on a dataset split: mean PSNR and SSIM, and each view's, as the trainer's
// checkpoints and mhg-eval report them.
#include <torch/torch.h>

#include <functional>
#include <vector>

#include "mhg/dataset/dnerf.h"
#include "mhg/train/deform_checkpoint.h"

namespace mhg::train {

struct SplitScore {
  double psnr = 0, ssim = 0;
  std::vector<double> viewPsnr, viewSsim;
  // The one-pixel silhouette band (losses.h): mean PSNR off it, and its mean share of the
  // squared error and of the pixels.
  double psnrOffBand = 0, bandShare = 0, bandPixels = 0;
};

// Scores `render` (a view -> its (H, W, 3) render) on every view of `split`; each render
// (clamped to [0, 1]) goes to `onView` when set.
SplitScore evaluateRenders(const dataset::Split& split, const Vec3f& background,
                           const std::function<torch::Tensor(const dataset::View&)>& render,
                           const std::function<void(size_t, const torch::Tensor&)>& onView = {});

// Renders every view of `split` over `background` with the model's own low-pass.
SplitScore evaluate(const DeformModel& model, const dataset::Split& split, const Vec3f& background,
                    const std::function<void(size_t, const torch::Tensor&)>& onView = {});

}  // namespace mhg::train
