#include "mhg/train/gaussian_adam.h"

#include <cmath>
#include <stdexcept>

namespace mhg::train {
namespace {
constexpr double kBeta1 = 0.9, kBeta2 = 0.999, kEps = 1e-15;  // 3DGS's epsilon
}

void GaussianAdam::attach(CanonicalGaussians* g, std::vector<double> lrs) {
  g_ = g;
  lr_ = std::move(lrs);
  m_.clear();
  v_.clear();
  for (torch::Tensor* t : g_->all()) {
    t->set_requires_grad(true);
    m_.push_back(torch::zeros_like(*t));
    v_.push_back(torch::zeros_like(*t));
  }
  steps_ = 0;
}

void GaussianAdam::zeroGrad() {
  for (torch::Tensor* t : g_->all())
    if (t->grad().defined()) t->mutable_grad().zero_();
}

void GaussianAdam::step() {
  torch::NoGradGuard guard;
  ++steps_;
  const double c1 = 1.0 - std::pow(kBeta1, static_cast<double>(steps_));
  const double c2 = 1.0 - std::pow(kBeta2, static_cast<double>(steps_));
  const auto all = g_->all();
  for (size_t k = 0; k < all.size(); ++k) {
    torch::Tensor& p = *all[k];
    if (!p.grad().defined() || p.numel() == 0) continue;
    const torch::Tensor& grad = p.grad();
    m_[k].mul_(kBeta1).add_(grad, 1.0 - kBeta1);
    v_[k].mul_(kBeta2).addcmul_(grad, grad, 1.0 - kBeta2);
    p.addcdiv_(m_[k], (v_[k] / c2).sqrt_().add_(kEps), -lr_[k] / c1);
  }
}

void GaussianAdam::keepAndAppend(const torch::Tensor& keep, const CanonicalGaussians& extra) {
  const auto all = g_->all();
  const auto extras = const_cast<CanonicalGaussians&>(extra).all();
  for (size_t k = 0; k < all.size(); ++k) {
    torch::Tensor kept = all[k]->detach().index({keep});
    const torch::Tensor add = extras[k]->detach();
    *all[k] = torch::cat({kept, add}, 0).set_requires_grad(true);
    m_[k] = torch::cat({m_[k].index({keep}), torch::zeros_like(add)}, 0);
    v_[k] = torch::cat({v_[k].index({keep}), torch::zeros_like(add)}, 0);
  }
}

void GaussianAdam::resetMoments(size_t tensor) {
  m_[tensor].zero_();
  v_[tensor].zero_();
}

std::vector<torch::Tensor> GaussianAdam::state() const {
  std::vector<torch::Tensor> s(m_.begin(), m_.end());
  s.insert(s.end(), v_.begin(), v_.end());
  s.push_back(torch::tensor(steps_));
  return s;
}

void GaussianAdam::setState(const std::vector<torch::Tensor>& s) {
  const size_t n = m_.size();
  if (s.size() != 2 * n + 1) throw std::invalid_argument("optimizer state has the wrong number of tensors");
  const auto all = g_->all();
  for (size_t k = 0; k < n; ++k) {
    if (s[k].sizes() != all[k]->sizes() || s[n + k].sizes() != all[k]->sizes())
      throw std::invalid_argument("optimizer state does not match the Gaussians");
    m_[k] = s[k].clone();
    v_[k] = s[n + k].clone();
  }
  steps_ = s[2 * n].item<int64_t>();
}

}  // namespace mhg::train
