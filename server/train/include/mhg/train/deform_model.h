#pragma once
// Deformable 3D Gaussians, the paper's initial model (DGS-style): canonical Gaussians and a
// deformation network (x, t) -> (dx, drotation, dscale) on positional encodings, with a skip
// connection into the middle layer. Sizes come from a profile: `paper` uses DGS's (8 layers of
// 256, 10 position and 6 time bands), `fast` a small network for a 2-core CPU. A checkpoint
// imported from DGS (dgs_import.h) keeps DGS's own layout where it differs from ours.
#include <torch/torch.h>

#include <string>

#include "mhg/scene/gaussian_cloud.h"
#include "mhg/train/rasterize.h"

namespace mhg::train {

struct DeformNetConfig {
  int layers = 8, width = 256, positionBands = 10, timeBands = 6;
  // DGS's layout for Blender scenes: the time encoding goes through a small network first
  // (timeNetWidth hidden units, one ReLU, timeNetOutputs features); 0 leaves it out (ours).
  int timeNetWidth = 0, timeNetOutputs = 30;
  // At the skip the encodings join before the previous layer's output (DGS) or after it (ours).
  bool encodingsFirstAtSkip = false;
  // The scale head is added to the scale (DGS) or to its log (ours, which keeps scales positive).
  bool linearScaleOffset = false;
  int timeFeatures() const { return timeNetWidth > 0 ? timeNetOutputs : 1 + 2 * timeBands; }
  int inputDim() const { return 3 * (1 + 2 * positionBands) + timeFeatures(); }
  // Whether the fused kernels (src/fused_deform_net.h) compute this layout: ours only.
  bool fusable() const { return timeNetWidth == 0 && !encodingsFirstAtSkip; }
  // The layer that takes the encodings again beside the previous layer's output.
  int skipLayer() const { return layers / 2 + 1; }
  int fanIn(int l) const { return l == 0 ? inputDim() : (l == skipLayer() ? width + inputDim() : width); }
};

// [x, sin(2^k x), cos(2^k x)] for k < bands (no pi factor, as DGS).
torch::Tensor positionalEncoding(const torch::Tensor& x, int bands);

class DeformNetImpl : public torch::nn::Module {
 public:
  explicit DeformNetImpl(const DeformNetConfig& config);
  // x (N, 3), t scalar: returns (dx (N, 3), drotation (N, 4), dscale (N, 3)). Float positions
  // that take no gradient (the trainer's case) go through the fused kernels
  // (src/fused_deform_net.h) where the layout is ours; others through forwardReference.
  std::tuple<torch::Tensor, torch::Tensor, torch::Tensor> forward(const torch::Tensor& x, double t);
  // The same network as LibTorch operators: the definition the fused path is tested against.
  std::tuple<torch::Tensor, torch::Tensor, torch::Tensor> forwardReference(const torch::Tensor& x, double t);
  const DeformNetConfig& config() const { return config_; }

 private:
  DeformNetConfig config_;
  torch::nn::ModuleList layers_;
  torch::nn::Linear timeIn_{nullptr}, timeOut_{nullptr};  // DGS's time network, when the layout has one
  torch::nn::Linear dxyz_{nullptr}, drot_{nullptr}, dscale_{nullptr};
};
TORCH_MODULE(DeformNet);

// The optimised canonical Gaussians as tensors (raw forms: log scales, opacity logits).
struct CanonicalGaussians {
  torch::Tensor means, logScales, rotations, logits, shDc, shRest;  // shDc (N, 1, 3), shRest (N, K-1, 3)
  int shDegree = 0;
  int64_t size() const { return means.size(0); }
  std::vector<torch::Tensor*> all() { return {&means, &logScales, &rotations, &logits, &shDc, &shRest}; }

  static CanonicalGaussians random(int64_t n, const Vec3& lo, const Vec3& hi, int shDegree, uint64_t seed);
  static CanonicalGaussians fromCloud(const GaussianCloud& cloud);
  GaussianCloud toCloud() const;
};

// Gaussians at time t: canonical ones moved by the network, or as they are when `net` is empty
// (the static warm-up).
GaussianTensors deformed(const CanonicalGaussians& g, DeformNet net, double t);

// The deformation's second difference in time at `points` (canonical positions, no gradient):
// the mean over them of |o(c - step) - 2 o(c) + o(c + step)|^2 for the position offset (in
// units of `scale`) and the rotation offset, c being t kept `step` inside [0, 1] (step at most
// 0.5). A jump between two training times (a thin part flipping between frames that each fit
// their own view) costs; steady motion does not.
torch::Tensor timeJerk(DeformNet& net, const torch::Tensor& points, double t, double step, double scale);

// The same Gaussians with SH cut to the first `degree` bands.
GaussianTensors withDegree(GaussianTensors g, int degree);

}  // namespace mhg::train
