// The hierarchy's motion in LibTorch against its definitions: per node equal to MotionEngine
// (what the server serves), per Gaussian equal to Eq. 1-3 evaluated chain by chain with the
// serving networks, on random trees with every edge type; gradients reach every network.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <random>

#include "../support/random_tree.h"
#include "mhg/hierarchy/motion_engine.h"
#include "mhg/math/so3.h"
#include "mhg/networks/hierarchy_motion.h"

using namespace mhg;
using namespace mhg::networks;

namespace {

// Eq. 1-3 for one point of node `id`: its chain from the nearest independent ancestor down,
// each network at the point as moved so far.
Rigid chainMotion(const MotionTree& tree, const NetworkBank& bank, int id, const Vec3& x, double tau) {
  std::vector<int> chain{id};
  while (!isIndependent(tree.node(chain.back()).edge)) chain.push_back(tree.node(chain.back()).parent);
  Rigid g;
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const MotionNode& n = tree.node(*it);
    if (isIndependent(n.edge)) {
      const MotionPrediction p = bank.predict(*it, x, tau);
      g = LocalMotion{p.R, p.center, p.T}.toRigid();
    } else {
      const MotionPrediction p = bank.predict(*it, g.apply(x), tau);
      Vec3 P = g.apply(p.center);
      if (n.edge == EdgeType::NonRigid) P += p.perturbation;
      g = LocalMotion{p.R, P, p.T}.toRigid().compose(g);
    }
  }
  return g;
}

// Float32 down a chain: LibTorch's sums split by its threads, in an order that varies from
// run to run (on a loaded machine a translation came 1.2e-5 off), so 3e-5.
void expectRigidNear(const torch::Tensor& q, const torch::Tensor& t, int64_t row, const Rigid& want, const char* what) {
  const Quat got(q[row][0].item<double>(), q[row][1].item<double>(), q[row][2].item<double>(), q[row][3].item<double>());
  EXPECT_GT(std::abs(got.dot(want.q)), 1 - 1e-5) << what << " row " << row;
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(t[row][a].item<double>(), want.t[a], 3e-5 * (1 + std::abs(want.t[a]))) << what << " row " << row;
}

struct Scene {
  MotionTree tree;
  std::shared_ptr<NetworkBank> bank;
  NetworkStack stack{nullptr};
  torch::Tensor nodeOf, canonical;
};

Scene randomScene(int nodes, unsigned seed, int gaussians) {
  Scene s;
  s.tree = test::randomTree(nodes, seed);
  // Random networks whose heads move every node by a fair amount (up to about a radian and
  // half the scene per node) without the amplification of test::randomBank's, which makes
  // float32 networks disagree by 1e-4 down a chain of six.
  NetworkBank bank = NetworkBank::random(NetworkConfig{}, InputNormalization{}, nodes, seed);
  std::vector<NodeNetwork> nets = bank.networks();
  for (NodeNetwork& n : nets)
    for (float& w : n.layers.back().weight) w *= 3.0f;
  s.bank = std::make_shared<NetworkBank>(bank.config(), bank.normalization(), std::move(nets));
  s.stack = NetworkStack(s.bank->config(), nodes);
  s.stack->load(*s.bank);
  s.stack->to(torch::kFloat64);  // as the reference past its float networks
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int64_t> node(0, nodes - 1);
  std::vector<int64_t> of(gaussians);
  for (int64_t& v : of) v = node(rng);
  s.nodeOf = torch::tensor(of);
  s.canonical = torch::rand({gaussians, 3}, torch::kFloat64) * 2 - 1;
  return s;
}

}  // namespace

TEST(HierarchyMotion, PerNodeIsWhatTheServerServes) {
  for (unsigned seed : {1u, 2u, 3u}) {
    Scene s = randomScene(13, seed, 200);
    const MotionEngine engine(std::make_shared<const MotionTree>(s.tree), s.bank);
    torch::NoGradGuard guard;
    for (double tau : {0.0, 0.37, 1.0}) {
      const RigidBatch g = hierarchyMotion(s.stack, s.bank->normalization(), s.tree, s.nodeOf, s.canonical, tau,
                                           MotionMode::PerNode);
      for (int64_t i = 0; i < 200; i += 7)
        expectRigidNear(g.q, g.t, i, engine.learnedGlobal(static_cast<int>(s.nodeOf[i].item<int64_t>()), tau), "per node");
      // Not a tree standing still: the deepest turns are large.
      const double turn = 2 * torch::acos(g.q.select(1, 0).abs().clamp_max(1)).max().item<double>();
      EXPECT_GT(turn, 0.5) << "radians";
    }
  }
}

TEST(HierarchyMotion, PerGaussianIsEachChainAtTheGaussiansOwnPoint) {
  for (unsigned seed : {4u, 5u}) {
    Scene s = randomScene(11, seed, 300);
    torch::NoGradGuard guard;
    const double tau = 0.61;
    const RigidBatch g = hierarchyMotion(s.stack, s.bank->normalization(), s.tree, s.nodeOf, s.canonical, tau,
                                         MotionMode::PerGaussian);
    for (int64_t i = 0; i < 300; i += 3) {
      const Vec3 x(s.canonical[i][0].item<double>(), s.canonical[i][1].item<double>(), s.canonical[i][2].item<double>());
      expectRigidNear(g.q, g.t, i, chainMotion(s.tree, *s.bank, static_cast<int>(s.nodeOf[i].item<int64_t>()), x, tau),
                      "per Gaussian");
    }
  }
}

TEST(HierarchyMotion, GradientsReachEveryNetworkOnAGaussiansChain) {
  Scene s = randomScene(9, 7, 400);
  const RigidBatch g = hierarchyMotion(s.stack, s.bank->normalization(), s.tree, s.nodeOf, s.canonical, 0.5,
                                       MotionMode::PerGaussian);
  g.apply(s.canonical).square().sum().backward();
  // The head's weights of every node: [nodes, width, 12]; each node owns or moves Gaussians.
  const torch::Tensor head = s.stack->parameters()[2 * s.bank->config().hiddenLayers].grad();
  ASSERT_TRUE(head.defined());
  for (int n = 0; n < s.tree.size(); ++n) EXPECT_GT(head[n].abs().sum().item<double>(), 0) << "node " << n;
}

TEST(HierarchyMotion, TheExponentialMapIsSmoothThroughZero) {
  const torch::Tensor w = torch::tensor({0.0f, 0.0f, 0.0f, 1e-5f, 0.0f, 0.0f, 1.0f, 2.0f, -0.5f}).reshape({3, 3});
  torch::Tensor leaf = w.clone().requires_grad_(true);
  const torch::Tensor q = quatExp(leaf);
  for (int r = 0; r < 3; ++r) {
    const Quat want = so3::exp(Vec3(w[r][0].item<double>(), w[r][1].item<double>(), w[r][2].item<double>()));
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(q[r][c].item<double>(), want.coeffs()[(c + 3) % 4], 1e-6);
  }
  q.sum().backward();
  EXPECT_TRUE(torch::isfinite(leaf.grad()).all().item<bool>());
}

TEST(HierarchyMotion, LocalMotionIsEachNetworkAtItsPointInTheServedParentFrame) {
  Scene s = randomScene(10, 8, 120);
  const MotionEngine engine(std::make_shared<const MotionTree>(s.tree), s.bank);
  torch::NoGradGuard guard;
  const double tau = 0.29;
  const LocalBatch l = localMotion(s.stack, s.bank->normalization(), s.tree, s.nodeOf, s.canonical, tau);
  ASSERT_EQ(l.rotation.size(0), 120);
  for (int64_t i = 0; i < 120; i += 5) {
    const int id = static_cast<int>(s.nodeOf[i].item<int64_t>());
    const MotionNode& n = s.tree.node(id);
    Vec3 x(s.canonical[i][0].item<double>(), s.canonical[i][1].item<double>(), s.canonical[i][2].item<double>());
    if (!isIndependent(n.edge)) x = engine.learnedGlobal(n.parent, tau).apply(x);
    const MotionPrediction p = s.bank->predict(id, x, tau);
    const Quat R(l.rotation.index({i}).norm().item<double>() > 0
                     ? so3::exp(Vec3(l.rotation[i][0].item<double>(), l.rotation[i][1].item<double>(), l.rotation[i][2].item<double>()))
                     : Quat::Identity());
    EXPECT_GT(std::abs(R.dot(p.R)), 1 - 1e-5) << "row " << i;
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(l.center[i][a].item<double>(), p.center[a], 1e-5 * (1 + std::abs(p.center[a]))) << "row " << i;
      EXPECT_NEAR(l.translation[i][a].item<double>(), p.T[a], 1e-5 * (1 + std::abs(p.T[a]))) << "row " << i;
    }
  }
}
