#include "mhg/train/densification.h"

#include <cmath>

namespace mhg::train {
namespace {

// Rotates vectors v (N, 3) by quaternions q (N, 4, w first).
torch::Tensor rotate(const torch::Tensor& q, const torch::Tensor& v) {
  const torch::Tensor n = q / q.norm(2, 1, true).clamp_min(1e-12);
  const torch::Tensor w = n.narrow(1, 0, 1), u = n.narrow(1, 1, 3);
  const torch::Tensor t = 2 * torch::cross(u, v, 1);
  return v + w * t + torch::cross(u, t, 1);
}

}  // namespace

void Densification::reset(int64_t gaussians) {
  gradAccum_ = torch::zeros({gaussians});
  denom_ = torch::zeros({gaussians});
}

bool Densification::restore(const std::vector<torch::Tensor>& state, int64_t gaussians) {
  if (state.size() != 2 || state[0].numel() != gaussians || state[1].numel() != gaussians) return false;
  gradAccum_ = state[0];
  denom_ = state[1];
  return true;
}

void Densification::observe(int it, const RenderAux& aux, const Camera& cam) {
  if (it > p_.densifyUntil) return;
  torch::NoGradGuard guard;
  // Screen-space gradient in NDC units (pixels x half the image size), as 3DGS thresholds it.
  const torch::Tensor g2 = aux.means2D.grad() * torch::tensor({0.5f * cam.width, 0.5f * cam.height});
  const torch::Tensor norm = g2.norm(2, 1);
  gradAccum_.index_put_({aux.visible}, gradAccum_.index({aux.visible}) + norm.index({aux.visible}));
  denom_.index_put_({aux.visible}, denom_.index({aux.visible}) + 1);
}

void Densification::step(int it, CanonicalGaussians& g, GaussianAdam& adam) {
  if (it > p_.densifyUntil) return;
  if (it > p_.densifyFrom && it % p_.densifyInterval == 0) densify(it, g, adam);
  if (it % p_.opacityResetInterval == 0 && it < p_.densifyUntil) resetOpacity(g, adam);
}

void Densification::densify(int it, CanonicalGaussians& g, GaussianAdam& adam) {
  torch::NoGradGuard guard;
  const torch::Tensor grads = gradAccum_ / denom_.clamp_min(1);
  const torch::Tensor maxScale = std::get<0>(g.logScales.exp().max(1));
  torch::Tensor hot = grads >= p_.gradThreshold;
  // Respect the Gaussian budget: when too many qualify, the largest gradients go first.
  const int64_t room = std::max<int64_t>(0, p_.maxGaussians - g.size());
  if (hot.sum().item<int64_t>() > room) {
    hot = torch::zeros_like(hot);
    if (room > 0) hot.index_put_({std::get<1>(grads.topk(room))}, true);
  }
  const torch::Tensor small = maxScale <= p_.percentDense * extent_;
  const torch::Tensor clone = hot & small, split = hot & ~small;

  CanonicalGaussians extra;
  extra.shDegree = g.shDegree;
  const auto src = g.all();
  const auto dst = extra.all();
  // Clones: copies. Splits: two samples each from the Gaussian, 1.6x smaller.
  const torch::Tensor si = split.nonzero().squeeze(1);
  const torch::Tensor ci = clone.nonzero().squeeze(1);
  const torch::Tensor s2 = torch::cat({si, si});
  for (size_t k = 0; k < src.size(); ++k)
    *dst[k] = torch::cat({src[k]->detach().index({ci}), src[k]->detach().index({s2})});
  if (s2.numel() > 0) {
    const int64_t nc = ci.numel();
    const torch::Tensor scales = g.logScales.detach().index({s2}).exp();
    const torch::Tensor q = g.rotations.detach().index({s2});
    const torch::Tensor local = torch::randn_like(scales) * scales;
    extra.means.narrow(0, nc, s2.numel()).add_(rotate(q, local));
    extra.logScales.narrow(0, nc, s2.numel()).copy_((scales / 1.6).log());
  }
  // Prune: nearly transparent or huge Gaussians, and the split originals.
  torch::Tensor keep = ~split & (torch::sigmoid(g.logits.detach().squeeze(1)) >= p_.pruneOpacity);
  if (it > p_.opacityResetInterval) keep = keep & (maxScale <= 0.1 * extent_);
  adam.keepAndAppend(keep, extra);
  reset(g.size());
}

void Densification::resetOpacity(CanonicalGaussians& g, GaussianAdam& adam) {
  torch::NoGradGuard guard;
  g.logits.clamp_max_(std::log(0.01 / 0.99));
  adam.resetMoments(3);
}

}  // namespace mhg::train
