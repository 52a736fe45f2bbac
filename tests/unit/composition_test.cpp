// The engine's per-node composition against a direct per-Gaussian implementation of
// paper Eq. 1-3, on random trees with all three edge types.
#include <gtest/gtest.h>

#include <random>

#include "../support/random_tree.h"
#include "mhg/hierarchy/motion_engine.h"
#include "mhg/math/so3.h"

using namespace mhg;

namespace {

// Ancestors of n up to and including the first independent node (root or uc), top first.
std::vector<int> chainOf(const MotionTree& tree, int n) {
  std::vector<int> chain{n};
  while (!isIndependent(tree.node(chain.back()).edge)) chain.push_back(tree.node(chain.back()).parent);
  return {chain.rbegin(), chain.rend()};
}

struct Direct {
  Vec3 x;
  Quat r;
};

// Eq. 2-3 applied literally: walk the chain top-down, moving the Gaussian by each local motion;
// each rc/nc rotation centre is P_C pushed through the chain above it (plus dP for nc); each
// network's input is the node's anchor pushed through the chain above it.
Direct direct(const MotionTree& tree, const LocalMotionModel& model, int n, const Vec3& x0, const Quat& r0,
              double t) {
  const std::vector<int> chain = chainOf(tree, n);
  std::vector<LocalMotion> applied;
  auto through = [&](Vec3 p) {
    for (const LocalMotion& a : applied) p = a.P + a.R * (p - a.P) + a.T;
    return p;
  };
  Vec3 x = x0;
  Quat r = r0;
  for (int id : chain) {
    const MotionNode& node = tree.node(id);
    const MotionPrediction pred = model.predict(id, through(node.anchor), t);
    LocalMotion a{pred.R, pred.center, pred.T};
    if (!isIndependent(node.edge)) {
      a.P = through(pred.center);
      if (node.edge == EdgeType::NonRigid) a.P += pred.perturbation;
    }
    x = a.P + a.R * (x - a.P) + a.T;
    r = a.R * r;
    applied.push_back(a);
  }
  return {x, r};
}

}  // namespace

TEST(Composition, EngineMatchesDirectEquations) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    const int nodes = 12 + 7 * static_cast<int>(seed);
    auto tree = std::make_shared<const MotionTree>(test::randomTree(nodes, seed));
    ASSERT_EQ(tree->validate(), "");
    auto bank = test::randomBank(nodes, 100 + seed);
    MotionEngine engine(tree, bank);
    ControlState state;
    state.nodes.resize(nodes);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (double t : {0.0, 0.37, 0.81}) {
      MotionFrame frame;
      engine.evaluate(t, state, &frame);
      for (int g = 0; g < 200; ++g) {
        const int n = std::uniform_int_distribution<int>(0, nodes - 1)(rng);
        const Vec3 x(u(rng), u(rng), u(rng));
        const Quat r = so3::exp(Vec3(u(rng), u(rng), u(rng)));
        const Direct d = direct(*tree, *bank, n, x, r, t);
        const Rigid& G = frame.nodes[n].global;
        EXPECT_LT((G.apply(x) - d.x).norm(), 1e-9) << "node " << n << " t " << t;
        EXPECT_LT(so3::angleBetween(G.q * r, d.r), 1e-9);
      }
    }
  }
}

TEST(Composition, EveryEdgeTypeIsExercisedAndMoves) {
  auto tree = std::make_shared<const MotionTree>(test::randomTree(30, 9));
  int counts[4] = {0, 0, 0, 0};
  for (const MotionNode& m : tree->nodes()) ++counts[static_cast<int>(m.edge)];
  for (int c : counts) EXPECT_GT(c, 0);
  MotionEngine engine(tree, test::randomBank(30, 5));
  ControlState s;
  s.nodes.resize(30);
  MotionFrame a, b;
  engine.evaluate(0.1, s, &a);
  engine.evaluate(0.6, s, &b);
  for (int n = 0; n < 30; ++n) EXPECT_GT((a.nodes[n].global.t - b.nodes[n].global.t).norm(), 1e-6) << n;
}

TEST(Composition, LocalFieldIsTheAffineMapOfTheDesign) {
  auto tree = std::make_shared<const MotionTree>(test::randomTree(10, 3));
  MotionEngine engine(tree, test::randomBank(10, 3));
  ControlState s;
  s.nodes.resize(10);
  MotionFrame f;
  engine.evaluate(0.5, s, &f);
  for (int n = 0; n < 10; ++n) {
    const MotionNode& m = tree->node(n);
    const Rigid expected = isIndependent(m.edge) ? f.nodes[n].local.toRigid()
                                                 : f.nodes[n].local.toRigid().compose(f.nodes[m.parent].global);
    EXPECT_LT((expected.apply(Vec3(1, 2, 3)) - f.nodes[n].global.apply(Vec3(1, 2, 3))).norm(), 1e-12);
  }
}
