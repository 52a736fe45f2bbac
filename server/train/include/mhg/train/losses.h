#pragma once
// Image losses and metrics of the 3DGS family, on (H, W, 3) tensors in [0, 1].
#include <torch/torch.h>

#include "mhg/math/types.h"

namespace mhg::train {

// Mean SSIM with the 11x11, sigma 1.5 Gaussian window (zero padded, as 3DGS computes it), on
// the CPU; differentiable in `a` (the render), `b` is the target.
torch::Tensor ssim(const torch::Tensor& a, const torch::Tensor& b);
// (1 - w) L1 + w (1 - SSIM); w = 0.2 is "L1 + 0.2 D-SSIM" of 3DGS and DGS.
torch::Tensor photometricLoss(const torch::Tensor& render, const torch::Tensor& target, double ssimWeight = 0.2);
double psnr(const torch::Tensor& render, const torch::Tensor& target);

// The pixels within one pixel of the target's silhouette (the object against `background`):
// an (H, W) bool mask, true where a 3x3 neighbourhood holds both object and background.
torch::Tensor silhouetteBand(const torch::Tensor& target, const Vec3f& background);

// A target's pixels by what they show, (H, W, 1) bool each: the silhouette band, and the
// background off it (pixels equal to `background` within half an 8-bit step).
struct BackgroundMasks {
  torch::Tensor band, background;
};
BackgroundMasks backgroundMasks(const torch::Tensor& target, const Vec3f& background);

// The target as if it had been composited over `colour`: background pixels take the colour,
// band pixels take `render` (detached: their coverage is not in the image, so they add no
// loss), the object's pixels stay.
torch::Tensor recomposited(const torch::Tensor& target, const BackgroundMasks& masks, const Vec3f& colour,
                           const torch::Tensor& render);

// How much of a render's error lies on the silhouette band.
struct EdgeSplit {
  double psnrOffBand = 0;  // PSNR over the pixels outside the band
  double bandShare = 0;    // the band's part of the squared error, 0..1
  double bandPixels = 0;   // the band's part of the pixels, 0..1
};
EdgeSplit edgeSplit(const torch::Tensor& render, const torch::Tensor& target, const torch::Tensor& band);

}  // namespace mhg::train
