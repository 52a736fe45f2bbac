#include "mhg/networks/flatten.h"

#include <chrono>
#include <stdexcept>

#include "fit_rows.h"
#include "mhg/networks/hierarchy_motion.h"

namespace mhg::networks {
namespace {

torch::Tensor rowsOf(const std::vector<Vec3>& v) {
  std::vector<float> f;
  f.reserve(3 * v.size());
  for (const Vec3& p : v)
    for (int a = 0; a < 3; ++a) f.push_back(static_cast<float>(p[a]));
  return torch::tensor(f).reshape({static_cast<int64_t>(v.size()), 3});
}

double tauAt(int k, int times) { return times > 1 ? static_cast<double>(k) / (times - 1) : 0.0; }

// Every node's served input at tau: its anchor, moved by the served parent chain for rc/nc.
torch::Tensor anchorInputs(NetworkStack& net, const InputNormalization& norm, const MotionTree& tree, double tau) {
  const int nodes = tree.size();
  const RigidBatch g = hierarchyMotion(net, norm, tree, torch::arange(nodes, torch::kInt64), torch::zeros({nodes, 3}),
                                       tau, MotionMode::PerNode);
  std::vector<torch::Tensor> rows;
  for (int n = 0; n < nodes; ++n) {
    const MotionNode& node = tree.node(n);
    torch::Tensor a = rowsOf({node.anchor});
    if (!isIndependent(node.edge))
      a = RigidBatch{g.q[node.parent].unsqueeze(0), g.t[node.parent].unsqueeze(0)}.apply(a);
    rows.push_back(a);
  }
  return torch::cat(rows);
}

struct Gap {
  double position = 0, rotationDeg = 0;
  void add(const RigidBatch& p, const RigidBatch& q, const torch::Tensor& x) {
    position += (p.apply(x) - q.apply(x)).norm(2, 1).mean().item<double>();
    const torch::Tensor dot = (p.q * q.q).sum(1).abs().clamp_max(1.0);
    rotationDeg += (2 * torch::acos(dot)).mean().item<double>() * 180.0 / 3.141592653589793;
  }
};

// Over the times, the mean distance between per-Gaussian and per-node motion of the points
// before and after, and between the per-node motions before and after (what moved as served).
struct Gaps {
  Gap before, after, served;
};
Gaps gapsAt(NetworkStack& before, NetworkStack& after, const InputNormalization& norm, const MotionTree& tree,
            const torch::Tensor& nodeOf, const torch::Tensor& x, int times) {
  Gaps g;
  for (int k = 0; k < times; ++k) {
    const double tau = tauAt(k, times);
    auto motion = [&](NetworkStack& net, MotionMode mode) {
      return hierarchyMotion(net, norm, tree, nodeOf, x, tau, mode);
    };
    const RigidBatch servedBefore = motion(before, MotionMode::PerNode),
                     servedAfter = motion(after, MotionMode::PerNode);
    g.before.add(motion(before, MotionMode::PerGaussian), servedBefore, x);
    g.after.add(motion(after, MotionMode::PerGaussian), servedAfter, x);
    g.served.add(servedAfter, servedBefore, x);
  }
  for (Gap* e : {&g.before, &g.after, &g.served}) e->position /= times, e->rotationDeg /= times;
  return g;
}

}  // namespace

NetworkBank flattenNetworks(const MotionTree& tree, const NetworkBank& bank, const FlattenOptions& o, const Logger& log,
                            FlattenReport* report, const std::vector<Vec3>& points, const std::vector<int>& nodeOf) {
  const auto start = std::chrono::steady_clock::now();
  const int nodes = tree.size();
  if (bank.size() != nodes) throw std::invalid_argument("flattenNetworks: the bank and the tree differ in nodes");
  if (points.size() != nodeOf.size()) throw std::invalid_argument("flattenNetworks: points and nodeOf differ in size");
  for (int n : nodeOf)
    if (n < 0 || n >= nodes) throw std::invalid_argument("flattenNetworks: a point's node is outside the tree");
  torch::NoGradGuard noGrad;
  const InputNormalization& norm = bank.normalization();
  const NetworkConfig& config = bank.config();
  const int point = config.pointInputs();
  NetworkStack before(config, nodes);
  before->load(bank);

  // The targets: each network's served output at every time, where the rows' inputs are.
  std::vector<torch::Tensor> X, Y;
  for (int k = 0; k < o.times; ++k) {
    const double tau = tauAt(k, o.times);
    const torch::Tensor encoded = encodeInputs(config, norm, anchorInputs(before, norm, tree, tau), tau);
    std::vector<torch::Tensor> out;
    for (int n = 0; n < nodes; ++n) out.push_back(before->forwardNode(n, encoded.narrow(0, n, 1)));
    X.push_back(encoded.unsqueeze(1));
    Y.push_back(torch::cat(out).unsqueeze(1));
  }
  const torch::Tensor x = torch::cat(X, 1), y = torch::cat(Y, 1);  // [nodes, times, ...]

  // The point's weights folded into the bias at the anchor's mid-clip input (exact for root
  // and uc nodes, whose anchor input does not move), then held at zero.
  NetworkStack after(config, nodes);
  after->load(bank);
  torch::Tensor w0 = after->named_parameters()["w0"], b0 = after->named_parameters()["b0"];
  const torch::Tensor mid = x.select(1, o.times / 2).narrow(1, 0, point);  // [nodes, point]
  b0.add_(torch::bmm(mid.unsqueeze(1), w0.narrow(1, 0, point)));
  w0.narrow(1, 0, point).zero_();
  torch::Tensor keep = torch::ones_like(w0);
  keep.narrow(1, 0, point).zero_();
  w0.register_hook([keep](const torch::Tensor& grad) { return grad * keep; });
  {
    torch::AutoGradMode grad(true);
    fitRows(after, x, y, o.steps, o.rate, o.times, log);
  }
  NetworkBank out = after->toBank(norm);
  if (report) {
    std::vector<int64_t> ids(nodeOf.begin(), nodeOf.end());
    const torch::Tensor of = torch::tensor(ids, torch::kInt64), at = rowsOf(points);
    const double unit = 1.0 / o.extent;
    if (!points.empty()) {
      const Gaps g = gapsAt(before, after, norm, tree, of, at, std::min(o.times, 64));
      report->gapBefore = g.before.position * unit;
      report->gapAfter = g.after.position * unit;
      report->gapRotationBeforeDeg = g.before.rotationDeg;
      report->gapRotationAfterDeg = g.after.rotationDeg;
      report->servedShift = g.served.position * unit;
    }
    report->steps = o.steps;
    report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return out;
}

}  // namespace mhg::networks
