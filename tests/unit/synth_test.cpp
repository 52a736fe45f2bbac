#include <gtest/gtest.h>

#include <set>

#include "mhg/hierarchy/motion_engine.h"
#include "mhg/synth/scenes.h"

using namespace mhg;
using namespace mhg::synth;

TEST(Synth, RobotArmHasTheRequiredStructure) {
  const SynthScene s = makeScene("robot_arm", {1, 5000, 3});
  ASSERT_EQ(s.tree.validate(), "");
  ASSERT_EQ(s.cloud.validate(), "");
  EXPECT_EQ(s.cloud.size(), 5000u);
  EXPECT_EQ(s.cloud.shDegree, 3);
  int rigidChain = 0, nonRigid = 0;
  for (const MotionNode& m : s.tree.nodes()) {
    if (m.name.rfind("link", 0) == 0 && m.edge == EdgeType::Rigid) ++rigidChain;
    if (m.name.rfind("finger", 0) == 0 && m.edge == EdgeType::NonRigid) ++nonRigid;
    EXPECT_GT(m.gaussians, 0u) << m.name;
  }
  EXPECT_GE(rigidChain, 4);
  EXPECT_EQ(nonRigid, 2);
  // The four links form one chain.
  for (int i = 2; i <= 4; ++i) EXPECT_EQ(s.tree.node(i).parent, i - 1);
}

TEST(Synth, PendulumHasAnUnconstrainedPart) {
  const SynthScene s = makeScene("pendulum", {3, 2000, 0});
  ASSERT_EQ(s.tree.validate(), "");
  bool uc = false;
  for (const MotionNode& m : s.tree.nodes()) uc |= m.edge == EdgeType::Unconstrained;
  EXPECT_TRUE(uc);
}

TEST(Synth, SeedVariesTheScene) {
  const SynthScene a = makeScene("robot_arm", {1, 2000, 0});
  const SynthScene b = makeScene("robot_arm", {2, 2000, 0});
  const SynthScene a2 = makeScene("robot_arm", {1, 2000, 0});
  EXPECT_EQ(a.cloud.positions, a2.cloud.positions);
  EXPECT_NE(a.cloud.positions, b.cloud.positions);
  EXPECT_NE(a.tree.node(0).color, b.tree.node(0).color);
  EXPECT_NE(a.motion->joints()[2].amplitude, b.motion->joints()[2].amplitude);
}

TEST(Synth, SurfacesAreTextured) {
  const SynthScene s = makeScene("robot_arm", {1, 20000, 0});
  // Within one part the base colour takes clearly different values (checker cells).
  float lo = 1e9f, hi = -1e9f;
  for (size_t i = 0; i < s.cloud.size(); ++i)
    if (s.cloud.nodeIds[i] == 1) {
      lo = std::min(lo, s.cloud.fDc[3 * i]);
      hi = std::max(hi, s.cloud.fDc[3 * i]);
    }
  EXPECT_GT((hi - lo) * kShC0, 0.2f);
}

TEST(Synth, BranchingHonoursTheNodeCount) {
  for (int n : {8, 64, 256}) {
    SynthOptions o;
    o.nodes = n;
    o.gaussians = 30000;
    const SynthScene s = makeScene("branching", o);
    EXPECT_EQ(s.tree.size(), n);
    EXPECT_EQ(s.tree.validate(), "");
  }
}

TEST(Synth, RejectsBadOptions) {
  EXPECT_THROW(makeScene("teapot", {}), std::invalid_argument);
  EXPECT_THROW(makeScene("robot_arm", {1, 10, 0}), std::invalid_argument);
  EXPECT_THROW(makeScene("robot_arm", {1, 600000, 0}), std::invalid_argument);
  EXPECT_THROW(makeScene("robot_arm", {1, 2000, 4}), std::invalid_argument);
}

TEST(Synth, GroundTruthMatchesTheHierarchyForRigidPartsAndBendsFingers) {
  const SynthScene s = makeScene("robot_arm", {1, 3000, 0});
  auto tree = std::make_shared<const MotionTree>(s.tree);
  MotionEngine engine(tree, s.motion);
  ControlState state;
  state.nodes.resize(tree->size());
  MotionFrame f;
  engine.evaluate(0.3, state, &f);
  const std::vector<Vec3f> gt = s.groundTruthPositions(0.3);
  double rigidErr = 0.0, bend = 0.0;
  for (size_t i = 0; i < s.cloud.size(); ++i) {
    const int n = s.cloud.nodeIds[i];
    const double d = (f.nodes[n].global.apply(s.cloud.position(i).cast<double>()) - gt[i].cast<double>()).norm();
    if (s.tree.node(n).edge == EdgeType::NonRigid) bend = std::max(bend, d);
    else rigidErr = std::max(rigidErr, d);
  }
  EXPECT_LT(rigidErr, 1e-5);
  EXPECT_GT(bend, 1e-3);  // fingers deviate from rigid motion: they bend
  // Parts move over time.
  const std::vector<Vec3f> later = s.groundTruthPositions(0.7);
  EXPECT_GT((later.back() - gt.back()).norm(), 1e-3f);
}
