#pragma once
// Adam over the canonical Gaussians' tensors with row-wise moments, so densification can
// keep, drop and append Gaussians without losing the state of the ones it keeps.
#include <torch/torch.h>

#include <vector>

#include "mhg/train/deform_model.h"

namespace mhg::train {

class GaussianAdam {
 public:
  // One learning rate per tensor of CanonicalGaussians::all().
  void attach(CanonicalGaussians* g, std::vector<double> lrs);
  void setLr(size_t tensor, double lr) { lr_[tensor] = lr; }
  void zeroGrad();
  void step();
  // Rows where `keep` is true stay (with their moments), then `extra`'s rows are appended
  // with zero moments. The Gaussians' tensors are replaced by new leaf tensors.
  void keepAndAppend(const torch::Tensor& keep, const CanonicalGaussians& extra);
  // Zeroes the moments of one tensor (after the opacity reset).
  void resetMoments(size_t tensor);
  // For checkpoints: moments and step count.
  std::vector<torch::Tensor> state() const;
  void setState(const std::vector<torch::Tensor>& s);

 private:
  CanonicalGaussians* g_ = nullptr;
  std::vector<double> lr_;
  std::vector<torch::Tensor> m_, v_;
  int64_t steps_ = 0;
};

}  // namespace mhg::train
