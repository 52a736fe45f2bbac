#include "mhg/networks/fit.h"

#include <chrono>
#include <cmath>
#include <random>

#include "fit_rows.h"
#include "mhg/hierarchy/motion_engine.h"
#include "mhg/hierarchy/motion_gap.h"
#include "mhg/math/so3.h"

namespace mhg::networks {
namespace {

ControlState defaultState(int nodes) {
  ControlState s;
  s.nodes.resize(nodes);
  return s;
}

void compare(const MotionTree& tree, std::shared_ptr<const LocalMotionModel> target,
             std::shared_ptr<const LocalMotionModel> fitted, double extent, FitReport* report) {
  const MotionGap gap = motionGap(tree, std::move(target), std::move(fitted), extent);
  report->maxRotationErrorDeg = gap.maxRotationDeg;
  report->meanRotationErrorDeg = gap.meanRotationDeg;
  report->maxPositionError = gap.maxPosition;
  report->meanPositionError = gap.meanPosition;
}

// The rotation vector of R closest to `previous`: following one continuous branch of the
// logarithm along time, so a joint that spins past pi keeps a smooth target.
Vec3 unwrappedLog(const Quat& R, const Vec3& previous) {
  const Vec3 w = so3::log(R);
  const double theta = w.norm();
  // At the identity any axis will do: continue along the previous one.
  if (theta < 1e-9 && previous.norm() < 1e-9) return w;
  const Vec3 axis = theta < 1e-9 ? Vec3(previous.normalized()) : Vec3(w / theta);
  Vec3 best = w;
  for (int m = -4; m <= 4; ++m) {
    const Vec3 c = axis * (theta + 2.0 * 3.141592653589793 * m);
    if ((c - previous).squaredNorm() < (best - previous).squaredNorm()) best = c;
  }
  return best;
}

// Rows a fitting step takes at random past this many.
constexpr int64_t kRowsPerStep = 256;

}  // namespace

void fitRows(NetworkStack& net, const torch::Tensor& X, const torch::Tensor& Y, int steps, double rate,
             int64_t rowsPerStep, const Logger& log) {
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(rate));
  // Rotation errors count more: a radian swings a whole part, a normalised unit of
  // translation is half the scene.
  const torch::Tensor weights = torch::tensor({4.f, 4.f, 4.f, 1.f, 1.f, 1.f, 1.f, 1.f, 1.f, 1.f, 1.f, 1.f});
  const int64_t batch = X.size(1);
  for (int step = 0; step < steps; ++step) {
    // Exponential decay to a hundredth of the rate over the run.
    const double lr = rate * std::pow(0.01, static_cast<double>(step) / std::max(1, steps));
    for (auto& g : adam.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
    adam.zero_grad();
    // Past rowsPerStep rows a step fits a random subset of them (the same for every node).
    torch::Tensor x = X, y = Y;
    if (batch > rowsPerStep) {
      const torch::Tensor rows = torch::randint(batch, {rowsPerStep}, torch::kInt64);
      x = X.index_select(1, rows);
      y = Y.index_select(1, rows);
    }
    const torch::Tensor loss = ((net->forward(x) - y).pow(2) * weights).mean();
    loss.backward();
    adam.step();
    if (log && (step + 1) % std::max(1, steps / 4) == 0)
      log("fitting node networks: step " + std::to_string(step + 1) + "/" + std::to_string(steps) + ", loss " +
          std::to_string(loss.item<double>()));
  }
}

NetworkBank fitNetworks(const MotionTree& tree, std::shared_ptr<const LocalMotionModel> target, const FitOptions& o,
                        const Logger& log, FitReport* report) {
  const auto start = std::chrono::steady_clock::now();
  torch::manual_seed(o.seed);
  const int nodes = tree.size();
  const int inDim = o.network.inputDim();
  const MotionEngine engine(std::make_shared<const MotionTree>(tree), target);
  const ControlState state = defaultState(nodes);

  // Inputs are what serving will feed: each node's anchor (and sample points) moved by the
  // as-learned parent chain; every node gets as many points, its own repeated where short.
  std::vector<std::vector<Vec3>> points(static_cast<size_t>(nodes));
  size_t perNode = 1;
  for (int n = 0; n < nodes; ++n) {
    points[static_cast<size_t>(n)].push_back(tree.node(n).anchor);
    if (static_cast<size_t>(n) < o.samples.size())
      for (const Vec3& p : o.samples[static_cast<size_t>(n)]) points[static_cast<size_t>(n)].push_back(p);
    perNode = std::max(perNode, points[static_cast<size_t>(n)].size());
  }
  const int64_t batch = static_cast<int64_t>(o.times) * static_cast<int64_t>(perNode);
  torch::Tensor X = torch::empty({nodes, batch, inDim});
  // Targets in the output layout: rotation vector, centre, translation, dP.
  torch::Tensor Y = torch::empty({nodes, batch, NetworkConfig::kOutputDim});
  auto xa = X.accessor<float, 3>();
  auto ya = Y.accessor<float, 3>();
  std::vector<float> encoded(inDim);
  MotionFrame frame;
  const double invScale = 1.0 / o.normalization.scale;
  std::vector<std::vector<Vec3>> lastRotation(static_cast<size_t>(nodes), std::vector<Vec3>(perNode, Vec3::Zero()));
  for (int k = 0; k < o.times; ++k) {
    const double tau = o.times > 1 ? static_cast<double>(k) / (o.times - 1) : 0.0;
    engine.evaluate(tau, state, &frame);
    for (int n = 0; n < nodes; ++n) {
      const MotionNode& node = tree.node(n);
      const std::vector<Vec3>& own = points[static_cast<size_t>(n)];
      for (size_t j = 0; j < perNode; ++j) {
        const Vec3& p = own[j % own.size()];
        const Vec3 x = isIndependent(node.edge) ? p : frame.nodes[node.parent].global.apply(p);
        const int64_t b = static_cast<int64_t>(k) * static_cast<int64_t>(perNode) + static_cast<int64_t>(j);
        encodeInput(o.network, o.normalization, x, tau, encoded.data());
        for (int i = 0; i < inDim; ++i) xa[n][b][i] = encoded[i];
        const MotionPrediction pr = target->predict(n, x, tau);
        Vec3& last = lastRotation[static_cast<size_t>(n)][j];
        const Vec3 r = last = unwrappedLog(pr.R, last);
        const Vec3 c = (pr.center - o.normalization.center) * invScale, t = pr.T * invScale,
                   d = pr.perturbation * invScale;
        const double row[12] = {r.x(), r.y(), r.z(), c.x(), c.y(), c.z(), t.x(), t.y(), t.z(), d.x(), d.y(), d.z()};
        for (int i = 0; i < 12; ++i) ya[n][b][i] = static_cast<float>(row[i]);
      }
    }
  }

  NetworkStack net(o.network, nodes);
  fitRows(net, X, Y, o.steps, 1e-2, kRowsPerStep, log);
  NetworkBank bank = net->toBank(o.normalization);
  if (report) {
    compare(tree, target, std::make_shared<NetworkBank>(bank), o.extent, report);
    report->steps = o.steps;
    report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return bank;
}

}  // namespace mhg::networks
