#pragma once
// 3DGS's adaptive density control, as a strategy apart from the trainer (as gsplat keeps it):
// it watches each iteration's screen-space mean gradients and, on the profile's schedule,
// clones small and splits large Gaussians whose mean gradient passes a threshold, prunes
// nearly transparent and huge ones, and resets opacities. A stage that does not densify
// (the hierarchy stages) simply has none.
#include <torch/torch.h>

#include <vector>

#include "mhg/imaging/camera.h"
#include "mhg/train/gaussian_adam.h"
#include "mhg/train/profile.h"

namespace mhg::train {

class Densification {
 public:
  // `extent`: the scene size the split/clone and prune thresholds are relative to.
  Densification(const TrainProfile& profile, double extent) : p_(profile), extent_(extent) {}

  // Fresh statistics for `gaussians` Gaussians.
  void reset(int64_t gaussians);
  // Iteration `it`'s gradients (after its backward pass), from the render's aux outputs.
  void observe(int it, const RenderAux& aux, const Camera& camera);
  // Iteration `it`'s changes to the set of Gaussians, keeping the optimiser's rows in step.
  void step(int it, CanonicalGaussians& g, GaussianAdam& adam);

  // For checkpoints: the statistics, and restoring them (false when they do not fit `gaussians`).
  std::vector<torch::Tensor> state() const { return {gradAccum_, denom_}; }
  bool restore(const std::vector<torch::Tensor>& state, int64_t gaussians);

 private:
  void densify(int it, CanonicalGaussians& g, GaussianAdam& adam);
  void resetOpacity(CanonicalGaussians& g, GaussianAdam& adam);

  TrainProfile p_;
  double extent_;
  torch::Tensor gradAccum_, denom_;  // per Gaussian: summed gradient norms, and how many views saw it
};

}  // namespace mhg::train
