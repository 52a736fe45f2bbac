#include "mhg/networks/fit.h"

#include <chrono>
#include <cmath>
#include <random>

#include "mhg/hierarchy/motion_engine.h"
#include "mhg/math/so3.h"
#include "mhg/networks/network_stack.h"

namespace mhg::networks {
namespace {

ControlState defaultState(int nodes) {
  ControlState s;
  s.nodes.resize(nodes);
  return s;
}

void compare(const MotionTree& tree, std::shared_ptr<const LocalMotionModel> target,
             std::shared_ptr<const LocalMotionModel> fitted, double extent, FitReport* report) {
  auto treePtr = std::make_shared<const MotionTree>(tree);
  const MotionEngine a(treePtr, std::move(target)), b(treePtr, std::move(fitted));
  const ControlState s = defaultState(tree.size());
  MotionFrame fa, fb;
  double sumRot = 0.0, sumPos = 0.0;
  int count = 0;
  report->maxRotationErrorDeg = report->maxPositionError = 0.0;
  for (int k = 0; k <= 100; ++k) {
    const double t = k / 100.0;
    a.evaluate(t, s, &fa);
    b.evaluate(t, s, &fb);
    for (int n = 0; n < tree.size(); ++n) {
      const double rot = so3::angleBetween(fa.nodes[n].local.R, fb.nodes[n].local.R) * 180.0 / 3.141592653589793;
      const Vec3 anchor = tree.node(n).anchor;
      const double pos = (fa.nodes[n].global.apply(anchor) - fb.nodes[n].global.apply(anchor)).norm() / extent;
      report->maxRotationErrorDeg = std::max(report->maxRotationErrorDeg, rot);
      report->maxPositionError = std::max(report->maxPositionError, pos);
      sumRot += rot;
      sumPos += pos;
      ++count;
    }
  }
  report->meanRotationErrorDeg = sumRot / count;
  report->meanPositionError = sumPos / count;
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

}  // namespace

NetworkBank fitNetworks(const MotionTree& tree, std::shared_ptr<const LocalMotionModel> target, const FitOptions& o,
                        const Logger& log, FitReport* report) {
  const auto start = std::chrono::steady_clock::now();
  torch::manual_seed(o.seed);
  const int nodes = tree.size();
  const int inDim = o.network.inputDim();
  const int batch = o.times;
  const MotionEngine engine(std::make_shared<const MotionTree>(tree), target);
  const ControlState state = defaultState(nodes);

  // Inputs are what serving will feed: each node's anchor moved by the as-learned parent chain.
  torch::Tensor X = torch::empty({nodes, batch, inDim});
  // Targets in the output layout: rotation vector, centre, translation, dP.
  torch::Tensor Y = torch::empty({nodes, batch, NetworkConfig::kOutputDim});
  auto xa = X.accessor<float, 3>();
  auto ya = Y.accessor<float, 3>();
  std::vector<float> encoded(inDim);
  MotionFrame frame;
  const double invScale = 1.0 / o.normalization.scale;
  std::vector<Vec3> lastRotation(nodes, Vec3::Zero());
  for (int k = 0; k < batch; ++k) {
    const double tau = batch > 1 ? static_cast<double>(k) / (batch - 1) : 0.0;
    engine.evaluate(tau, state, &frame);
    for (int n = 0; n < nodes; ++n) {
      const MotionNode& node = tree.node(n);
      const Vec3 x = isIndependent(node.edge) ? node.anchor : frame.nodes[node.parent].global.apply(node.anchor);
      encodeInput(o.network, o.normalization, x, tau, encoded.data());
      for (int i = 0; i < inDim; ++i) xa[n][k][i] = encoded[i];
      const MotionPrediction p = target->predict(n, x, tau);
      const Vec3 r = lastRotation[n] = unwrappedLog(p.R, lastRotation[n]);
      const Vec3 c = (p.center - o.normalization.center) * invScale, t = p.T * invScale, d = p.perturbation * invScale;
      const double row[12] = {r.x(), r.y(), r.z(), c.x(), c.y(), c.z(), t.x(), t.y(), t.z(), d.x(), d.y(), d.z()};
      for (int i = 0; i < 12; ++i) ya[n][k][i] = static_cast<float>(row[i]);
    }
  }

  NetworkStack net(o.network, nodes);
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-2));
  // Rotation errors count more: a radian swings a whole part, a normalised unit of
  // translation is half the scene.
  const torch::Tensor weights = torch::tensor({4.f, 4.f, 4.f, 1.f, 1.f, 1.f, 1.f, 1.f, 1.f, 1.f, 1.f, 1.f});
  double lastLoss = 0.0;
  for (int step = 0; step < o.steps; ++step) {
    // Exponential decay from 1e-2 to 1e-4 over the run.
    const double lr = 1e-2 * std::pow(0.01, static_cast<double>(step) / std::max(1, o.steps));
    for (auto& g : adam.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
    adam.zero_grad();
    const torch::Tensor loss = ((net->forward(X) - Y).pow(2) * weights).mean();
    loss.backward();
    adam.step();
    if (log && (step + 1) % std::max(1, o.steps / 4) == 0) {
      lastLoss = loss.item<double>();
      log("fitting node networks: step " + std::to_string(step + 1) + "/" + std::to_string(o.steps) + ", loss " +
          std::to_string(lastLoss));
    }
  }
  NetworkBank bank = net->toBank(o.normalization);
  if (report) {
    compare(tree, target, std::make_shared<NetworkBank>(bank), o.extent, report);
    report->steps = o.steps;
    report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return bank;
}

}  // namespace mhg::networks
