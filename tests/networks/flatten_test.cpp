// Flattening the node networks to the served motion (mhg/networks/flatten.h): on random trees
// with every edge type and networks that vary over their nodes, the per-Gaussian motion equals
// the per-node one everywhere, while the per-node motion, what the server shows, stays where it
// was, at times between those fitted too.
#include "mhg/networks/flatten.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <random>
#include <stdexcept>

#include "../support/random_tree.h"
#include "mhg/networks/hierarchy_motion.h"

using namespace mhg;
using namespace mhg::networks;

namespace {

struct Points {
  std::vector<Vec3> x;
  std::vector<int> nodeOf;
};

Points randomPoints(int nodes, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Points p;
  for (int i = 0; i < count; ++i) {
    p.x.emplace_back(u(rng), u(rng), u(rng));
    p.nodeOf.push_back(i % nodes);
  }
  return p;
}

torch::Tensor tensorOf(const std::vector<Vec3>& v) {
  torch::Tensor t = torch::empty({static_cast<int64_t>(v.size()), 3});
  for (size_t i = 0; i < v.size(); ++i)
    for (int a = 0; a < 3; ++a) t[static_cast<int64_t>(i)][a] = static_cast<float>(v[i][a]);
  return t;
}

// Mean |A(x) - B(x)| over the points and a few times between the flattening's.
double meanGap(const MotionTree& tree, const NetworkBank& a, MotionMode ma, const NetworkBank& b, MotionMode mb,
               const Points& p) {
  torch::NoGradGuard noGrad;
  NetworkStack sa(a.config(), a.size()), sb(b.config(), b.size());
  sa->load(a);
  sb->load(b);
  const torch::Tensor x = tensorOf(p.x), of = torch::tensor(std::vector<int64_t>(p.nodeOf.begin(), p.nodeOf.end()));
  double sum = 0;
  const double taus[] = {0.03, 0.31, 0.52, 0.77, 0.98};
  for (double tau : taus) {
    const RigidBatch ga = hierarchyMotion(sa, a.normalization(), tree, of, x, tau, ma);
    const RigidBatch gb = hierarchyMotion(sb, b.normalization(), tree, of, x, tau, mb);
    sum += (ga.apply(x) - gb.apply(x)).norm(2, 1).mean().item<double>();
  }
  return sum / 5;
}

// Random networks of the fast profile's shape whose heads move every node by up to about a
// radian and half the scene over time, and whose weights on the point are a fifth of the
// initialisation's, so each varies over the scene by a tenth of its motion, about what
// decomposition leaves (test::randomBank's 8x heads vary by several scene sizes).
std::shared_ptr<NetworkBank> movingBank(int nodes, unsigned seed) {
  const NetworkBank bank = NetworkBank::random(NetworkConfig{}, InputNormalization{}, nodes, seed);
  const int pointInputs = 3 + 6 * bank.config().positionBands;
  std::vector<NodeNetwork> nets = bank.networks();
  for (NodeNetwork& n : nets) {
    DenseLayer& first = n.layers.front();
    for (int o = 0; o < first.out; ++o)
      for (int i = 0; i < pointInputs; ++i) first.weight[static_cast<size_t>(o * first.in + i)] *= 0.2f;
    for (float& w : n.layers.back().weight) w *= 3.0f;
  }
  return std::make_shared<NetworkBank>(bank.config(), bank.normalization(), std::move(nets));
}

}  // namespace

TEST(Flatten, PerGaussianMotionComesToEqualTheServedOne) {
  for (unsigned seed : {3u, 8u}) {
    const int nodes = 6;
    const MotionTree tree = test::randomTree(nodes, seed);
    const std::shared_ptr<NetworkBank> bank = movingBank(nodes, seed);
    const Points sample = randomPoints(nodes, 64 * nodes, seed), heldOut = randomPoints(nodes, 32 * nodes, seed + 100);
    FlattenOptions o;
    o.steps = 1000;
    o.times = 64;
    FlattenReport r;
    const NetworkBank flat = flattenNetworks(tree, *bank, o, Logger(), &r, sample.x, sample.nodeOf);

    const double before = meanGap(tree, *bank, MotionMode::PerGaussian, *bank, MotionMode::PerNode, heldOut);
    const double after = meanGap(tree, flat, MotionMode::PerGaussian, flat, MotionMode::PerNode, heldOut);
    const double served = meanGap(tree, flat, MotionMode::PerNode, *bank, MotionMode::PerNode, heldOut);
    ASSERT_GT(before, 0.05) << "seed " << seed << ": the random networks must vary over their nodes";
    EXPECT_LT(after, 1e-5) << "seed " << seed << ": every network reads time alone";
    EXPECT_LT(served, 0.1 * before) << "seed " << seed;
    // The report measures the same on its own sample.
    EXPECT_NEAR(r.gapBefore, before, 0.25 * before) << "seed " << seed;
    EXPECT_LT(r.gapAfter, 1e-5) << "seed " << seed;
    EXPECT_LT(r.servedShift, 0.1 * r.gapBefore) << "seed " << seed;
    EXPECT_EQ(r.steps, 1000);
    const int point = flat.config().pointInputs();
    for (const NodeNetwork& n : flat.networks())
      for (int out = 0; out < n.layers.front().out; ++out)
        for (int in = 0; in < point; ++in)
          ASSERT_EQ(n.layers.front().weight[static_cast<size_t>(out * n.layers.front().in + in)], 0.f);
  }
}

TEST(Flatten, RefusesASampleThatDoesNotFitTheTree) {
  const MotionTree tree = test::randomTree(4, 1);
  const std::shared_ptr<NetworkBank> bank = test::randomBank(4, 1);
  FlattenOptions o;
  o.steps = 1;
  EXPECT_THROW(flattenNetworks(tree, *bank, o, Logger(), nullptr, {Vec3::Zero()}, {4}), std::invalid_argument);
  EXPECT_THROW(flattenNetworks(tree, *bank, o, Logger(), nullptr, {Vec3::Zero()}, {}), std::invalid_argument);
  EXPECT_THROW(flattenNetworks(test::randomTree(5, 1), *bank, o, Logger(), nullptr), std::invalid_argument);
}
