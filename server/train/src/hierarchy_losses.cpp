#include "mhg/train/hierarchy_losses.h"

#include <cmath>

#include "mhg/networks/hierarchy_motion.h"

namespace mhg::train {

namespace {

struct NodeStats {
  torch::Tensor count;  // [nodes] float
  torch::Tensor used;   // [nodes] bool: has Gaussians
};

NodeStats stats(const torch::Tensor& nodeOf, int nodes, const torch::TensorOptions& o) {
  NodeStats s;
  s.count = torch::zeros({nodes}, o).index_add_(0, nodeOf, torch::ones({nodeOf.size(0)}, o));
  s.used = s.count > 0;
  return s;
}

// Per node: the mean of x's rows [nodes, d] (zero where a node has none).
torch::Tensor nodeMean(const torch::Tensor& x, const torch::Tensor& nodeOf, const NodeStats& s) {
  const torch::Tensor sum = torch::zeros({s.count.size(0), x.size(1)}, x.options()).index_add(0, nodeOf, x);
  return sum / s.count.clamp_min(1).unsqueeze(1);
}

// Per node: (1/n) sum_i |x_i - mean|^2.
torch::Tensor nodeVariance(const torch::Tensor& x, const torch::Tensor& nodeOf, const NodeStats& s) {
  const torch::Tensor d = x - nodeMean(x, nodeOf, s).index_select(0, nodeOf);
  const torch::Tensor sq = torch::zeros({s.count.size(0)}, x.options()).index_add(0, nodeOf, (d * d).sum(1));
  return sq / s.count.clamp_min(1);
}

torch::Tensor meanOverUsed(const torch::Tensor& perNode, const torch::Tensor& used) {
  const torch::Tensor n = used.sum();
  return (perNode * used.to(perNode.scalar_type())).sum() / n.clamp_min(1).to(perNode.scalar_type());
}

}  // namespace

std::vector<double> paperAlpha(const MotionTree& tree, double rigid) {
  std::vector<double> a(tree.size(), 0.0);
  for (const MotionNode& n : tree.nodes())
    if (!isIndependent(n.edge)) a[n.id] = rigid;
  return a;
}

torch::Tensor spatialConsistency(const LocalPredictions& p, const std::vector<double>& alpha, double scale) {
  const int nodes = static_cast<int>(alpha.size());
  const NodeStats s = stats(p.nodeOf, nodes, p.center.options());
  // (1/n^2) sum_ij |a_i - a_j|^2 = 2 (1/n) sum_i |a_i - mean|^2
  const torch::Tensor pairs = 2 * nodeVariance(p.center, p.nodeOf, s) / (scale * scale);
  const torch::Tensor a = torch::tensor(alpha, p.center.options());
  return meanOverUsed(a * pairs, s.used);
}

torch::Tensor temporalConsistency(const LocalPredictions& p, int nodes, double scale) {
  const NodeStats s = stats(p.nodeOf, nodes, p.rotation.options());
  const torch::Tensor v = nodeVariance(p.rotation, p.nodeOf, s) +
                          nodeVariance(p.translation, p.nodeOf, s) / (scale * scale);
  return meanOverUsed(v, s.used);
}

torch::Tensor hierarchicalOrthogonality(const LocalPredictions& p, const MotionTree& tree) {
  const NodeStats s = stats(p.nodeOf, tree.size(), p.rotation.options());
  const torch::Tensor q = networks::quatExp(nodeMean(p.rotation, p.nodeOf, s));  // [nodes, 4]
  std::vector<int64_t> parents, children;
  const auto used = s.used.accessor<bool, 1>();
  for (const MotionNode& n : tree.nodes())
    if (n.parent >= 0 && used[n.id] && used[n.parent]) parents.push_back(n.parent), children.push_back(n.id);
  if (parents.empty()) return torch::zeros({}, p.rotation.options());
  const torch::Tensor qp = q.index_select(0, torch::tensor(parents)), qc = q.index_select(0, torch::tensor(children));
  // Rp^-1 Rc; its angle 2 atan2(|v|, |w|), |v| kept off zero for the gradient.
  const torch::Tensor conj = torch::tensor({1.0, -1.0, -1.0, -1.0}, qp.options());
  const torch::Tensor r = networks::quatMultiply(qp * conj, qc);
  const torch::Tensor w = r.select(1, 0), x = r.select(1, 1), y = r.select(1, 2), z = r.select(1, 3);
  const torch::Tensor angle = 2 * torch::atan2((x * x + y * y + z * z + 1e-20).sqrt(), w.abs());
  return torch::exp(-std::sqrt(2.0) * angle).mean();
}

}  // namespace mhg::train
