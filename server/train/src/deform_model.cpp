#include "mhg/train/deform_model.h"

#include <algorithm>
#include <cmath>

#include "fused_deform_net.h"

namespace mhg::train {

torch::Tensor positionalEncoding(const torch::Tensor& x, int bands) {
  std::vector<torch::Tensor> parts{x};
  for (int k = 0; k < bands; ++k) {
    const double f = std::ldexp(1.0, k);
    parts.push_back(torch::sin(x * f));
    parts.push_back(torch::cos(x * f));
  }
  return torch::cat(parts, -1);
}

DeformNetImpl::DeformNetImpl(const DeformNetConfig& c) : config_(c) {
  layers_ = register_module("layers", torch::nn::ModuleList());
  for (int l = 0; l < c.layers; ++l) layers_->push_back(torch::nn::Linear(c.fanIn(l), c.width));
  if (c.timeNetWidth > 0) {
    timeIn_ = register_module("time_in", torch::nn::Linear(1 + 2 * c.timeBands, c.timeNetWidth));
    timeOut_ = register_module("time_out", torch::nn::Linear(c.timeNetWidth, c.timeNetOutputs));
  }
  dxyz_ = register_module("dxyz", torch::nn::Linear(c.width, 3));
  drot_ = register_module("drot", torch::nn::Linear(c.width, 4));
  dscale_ = register_module("dscale", torch::nn::Linear(c.width, 3));
  // Start as the identity deformation.
  for (auto* head : {&dxyz_, &drot_, &dscale_}) {
    torch::NoGradGuard guard;
    (*head)->weight.mul_(0.01);
    (*head)->bias.zero_();
  }
}

std::tuple<torch::Tensor, torch::Tensor, torch::Tensor> DeformNetImpl::forward(const torch::Tensor& x, double t) {
  if (!config_.fusable() || !detail::fusedDeformApplies(x)) return forwardReference(x, t);
  std::vector<torch::Tensor> params;
  for (int l = 0; l < config_.layers; ++l) {
    const auto& layer = layers_[l]->as<torch::nn::Linear>();
    params.push_back(layer->weight);
    params.push_back(layer->bias);
  }
  for (const auto* head : {&dxyz_, &drot_, &dscale_}) {
    params.push_back((*head)->weight);
    params.push_back((*head)->bias);
  }
  const torch::Tensor out = detail::fusedDeformForward(x, t, config_, params);
  return {out.narrow(1, 0, 3), out.narrow(1, 3, 4), out.narrow(1, 7, 3)};
}

std::tuple<torch::Tensor, torch::Tensor, torch::Tensor> DeformNetImpl::forwardReference(const torch::Tensor& x,
                                                                                        double t) {
  const auto n = x.size(0);
  torch::Tensor time = positionalEncoding(torch::full({n, 1}, t, x.options()), config_.timeBands);
  if (timeIn_) time = timeOut_->forward(torch::relu(timeIn_->forward(time)));
  const torch::Tensor input = torch::cat({positionalEncoding(x, config_.positionBands), time}, 1);
  torch::Tensor h = input;
  for (int l = 0; l < config_.layers; ++l) {
    if (l == config_.skipLayer())
      h = config_.encodingsFirstAtSkip ? torch::cat({input, h}, 1) : torch::cat({h, input}, 1);
    h = torch::relu(layers_[l]->as<torch::nn::Linear>()->forward(h));
  }
  return {dxyz_->forward(h), drot_->forward(h), dscale_->forward(h)};
}

CanonicalGaussians CanonicalGaussians::random(int64_t n, const Vec3& lo, const Vec3& hi, int shDegree, uint64_t seed) {
  torch::manual_seed(seed);
  CanonicalGaussians g;
  g.shDegree = shDegree;
  const torch::Tensor l = torch::tensor({lo.x(), lo.y(), lo.z()}, torch::kFloat32);
  const torch::Tensor h = torch::tensor({hi.x(), hi.y(), hi.z()}, torch::kFloat32);
  g.means = l + torch::rand({n, 3}) * (h - l);
  // Scale from the mean spacing of the points, as 3DGS's nearest-neighbour rule gives on
  // uniform points.
  const double volume = std::max(1e-9, (hi - lo).prod());
  const double spacing = std::cbrt(volume / static_cast<double>(n));
  g.logScales = torch::full({n, 3}, std::log(0.5 * spacing));
  g.rotations = torch::cat({torch::ones({n, 1}), torch::zeros({n, 3})}, 1);
  g.logits = torch::full({n, 1}, std::log(0.1 / 0.9));
  g.shDc = (torch::rand({n, 1, 3}) - 0.5) * 0.2;
  g.shRest = torch::zeros({n, shCoefficients(shDegree) - 1, 3});
  return g;
}

CanonicalGaussians CanonicalGaussians::fromCloud(const GaussianCloud& c) {
  CanonicalGaussians g;
  const int64_t n = static_cast<int64_t>(c.size());
  const int rest = shCoefficients(c.shDegree) - 1;
  g.shDegree = c.shDegree;
  auto t = [](const std::vector<float>& v, std::vector<int64_t> shape) { return torch::tensor(v).reshape(shape); };
  g.means = t(c.positions, {n, 3});
  g.logScales = t(c.scales, {n, 3});
  g.rotations = t(c.rotations, {n, 4});
  g.logits = t(c.opacity, {n, 1});
  g.shDc = t(c.fDc, {n, 1, 3});
  // Channel-major on disk: (N, 3, rest) -> (N, rest, 3).
  g.shRest = rest ? t(c.fRest, {n, 3, rest}).transpose(1, 2).contiguous() : torch::zeros({n, 0, 3});
  return g;
}

GaussianCloud CanonicalGaussians::toCloud() const {
  GaussianCloud c;
  const int64_t n = size();
  c.resize(static_cast<size_t>(n), shDegree);
  auto copy = [](const torch::Tensor& t, std::vector<float>& out) {
    const torch::Tensor x = t.detach().to(torch::kFloat32).contiguous();
    std::copy(x.data_ptr<float>(), x.data_ptr<float>() + x.numel(), out.begin());
  };
  copy(means, c.positions);
  copy(logScales, c.scales);
  copy(rotations, c.rotations);
  copy(logits, c.opacity);
  copy(shDc, c.fDc);
  if (shRest.size(1) > 0) copy(shRest.transpose(1, 2), c.fRest);
  std::fill(c.nodeIds.begin(), c.nodeIds.end(), 0);
  return c;
}

GaussianTensors deformed(const CanonicalGaussians& g, DeformNet net, double t) {
  GaussianTensors out;
  const torch::Tensor sh = torch::cat({g.shDc, g.shRest}, 1);
  if (!net) {
    out = {g.means, g.logScales.exp(), g.rotations, torch::sigmoid(g.logits), sh};
    return out;
  }
  auto [dx, dq, ds] = net->forward(g.means.detach(), t);
  // Offsets as DGS applies them: added to positions and to the normalised rotation. Our scale
  // offset is added in log space, which keeps scales positive; DGS's to the scale, whose sign
  // its rasterizer ignores (the covariance holds its square).
  const torch::Tensor q = g.rotations / g.rotations.norm(2, 1, true).clamp_min(1e-12);
  const torch::Tensor scales =
      net->config().linearScaleOffset ? (g.logScales.exp() + ds).abs() : (g.logScales + ds).exp();
  out = {g.means + dx, scales, q + dq, torch::sigmoid(g.logits), sh};
  return out;
}

torch::Tensor timeJerk(DeformNet& net, const torch::Tensor& points, double t, double step, double scale) {
  step = std::clamp(step, 1e-6, 0.5);  // both neighbours inside [0, 1]
  const double c = std::clamp(t, step, 1.0 - step);
  auto [x0, q0, s0] = net->forward(points, c - step);
  auto [x1, q1, s1] = net->forward(points, c);
  auto [x2, q2, s2] = net->forward(points, c + step);
  const torch::Tensor dx = (x0 - 2 * x1 + x2) / scale, dq = q0 - 2 * q1 + q2;
  return dx.pow(2).sum(1).mean() + dq.pow(2).sum(1).mean();
}

GaussianTensors withDegree(GaussianTensors g, int degree) {
  g.sh = g.sh.narrow(1, 0, shCoefficients(degree));
  return g;
}

}  // namespace mhg::train
