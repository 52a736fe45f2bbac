// Every control of the design's section 3 on a small tree with all edge types.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "../support/random_tree.h"
#include "mhg/control/motion_controller.h"
#include "mhg/math/so3.h"

using namespace mhg;

namespace {

// 0 root; 1 rc of 0; 2 rc of 1; 3 uc of 1; 4 nc of 1; 5 rc of 2.
std::shared_ptr<const MotionTree> smallTree() {
  std::vector<MotionNode> n(6);
  const int parent[6] = {-1, 0, 1, 1, 1, 2};
  const EdgeType edge[6] = {EdgeType::Root, EdgeType::Rigid, EdgeType::Rigid, EdgeType::Unconstrained,
                            EdgeType::NonRigid, EdgeType::Rigid};
  for (int i = 0; i < 6; ++i) {
    n[i].id = i;
    n[i].name = "n" + std::to_string(i);
    n[i].parent = parent[i];
    n[i].layer = parent[i] < 0 ? 0 : n[parent[i]].layer + 1;
    n[i].edge = edge[i];
    n[i].anchor = Vec3(0.1 * i, -0.2 * i, 0.3);
    n[i].canonicalCenter = Vec3(0.05 * i, 0.1, -0.1 * i);
  }
  return std::make_shared<const MotionTree>(n);
}

class Controls : public ::testing::Test {
 protected:
  Controls()
      : tree_(smallTree()),
        engine_(std::make_shared<MotionEngine>(tree_, test::randomBank(6, 42))),
        controller_(engine_, 2.0, 2.0, [this] { return clock_; }) {
    apply(PlaybackCommand{PlaybackCommand::Kind::Pause});
    apply(PlaybackCommand{PlaybackCommand::Kind::Seek, 0.3});
  }

  CommandResult apply(const Command& c) { return controller_.apply(c); }
  MotionFrame frame(double t) {
    MotionFrame f;
    controller_.frame(t, &f);
    return f;
  }
  static bool sameRigid(const Rigid& a, const Rigid& b, double tol = 1e-12) {
    return so3::angleBetween(a.q, b.q) < tol && (a.t - b.t).norm() < tol;
  }
  static bool sameRT(const LocalMotion& a, const LocalMotion& b, double tol = 1e-12) {
    return so3::angleBetween(a.R, b.R) < tol && (a.T - b.T).norm() < tol;
  }

  double clock_ = 100.0;
  std::shared_ptr<const MotionTree> tree_;
  std::shared_ptr<MotionEngine> engine_;
  MotionController controller_;
};

}  // namespace

TEST_F(Controls, FreezeRestIsIdentityLocalMotion) {
  const MotionFrame before = frame(0.3);
  ASSERT_TRUE(apply(FreezeCommand{1, FreezeMode::Rest}).ok);
  const MotionFrame after = frame(0.3);
  EXPECT_LT(so3::angleBetween(after.nodes[1].local.R, Quat::Identity()), 1e-15);
  EXPECT_LT(after.nodes[1].local.T.norm(), 1e-15);
  // Its ancestor's local motion is untouched.
  EXPECT_TRUE(sameRT(before.nodes[0].local, after.nodes[0].local));
  EXPECT_LT((before.nodes[0].local.P - after.nodes[0].local.P).norm(), 1e-15);
  // Its children keep their R and T (network outputs), but rc/nc children move globally.
  for (int c : {2, 4, 5}) {
    EXPECT_TRUE(sameRT(before.nodes[c].local, after.nodes[c].local)) << c;
    EXPECT_FALSE(sameRigid(before.nodes[c].global, after.nodes[c].global, 1e-6)) << c;
  }
  // The joint of a rc child moves with the edited parent.
  EXPECT_GT((before.nodes[2].local.P - after.nodes[2].local.P).norm(), 1e-6);
  // A uc child does not care.
  EXPECT_TRUE(sameRigid(before.nodes[3].global, after.nodes[3].global));
  // The frozen node now moves exactly with its parent.
  EXPECT_TRUE(sameRigid(after.nodes[1].global, after.nodes[0].global, 1e-12));
}

TEST_F(Controls, FreezeHoldKeepsTheLocalMotionOfTheFreezeTime) {
  const MotionFrame at = frame(0.3);
  ASSERT_TRUE(apply(FreezeCommand{2, FreezeMode::Hold}).ok);
  for (double t : {0.0, 0.5, 0.9}) {
    const MotionFrame f = frame(t);
    EXPECT_TRUE(sameRT(f.nodes[2].local, at.nodes[2].local)) << t;
    // The parent still moves, and so does the held node's joint.
    EXPECT_FALSE(sameRT(f.nodes[1].local, at.nodes[1].local, 1e-6)) << t;
  }
  // Re-freezing in hold keeps the first captured value (absolute, idempotent).
  clock_ += 0.5;
  apply(PlaybackCommand{PlaybackCommand::Kind::Seek, 0.8});
  ASSERT_TRUE(apply(FreezeCommand{2, FreezeMode::Hold}).ok);
  EXPECT_TRUE(sameRT(frame(0.1).nodes[2].local, at.nodes[2].local));
  ASSERT_TRUE(apply(FreezeCommand{2, FreezeMode::None}).ok);
  EXPECT_TRUE(sameRT(frame(0.3).nodes[2].local, at.nodes[2].local));
  EXPECT_FALSE(sameRT(frame(0.8).nodes[2].local, at.nodes[2].local, 1e-6));
}

TEST_F(Controls, ScaleZeroGivesIdentity) {
  ASSERT_TRUE(apply(ScaleCommand{4, 0.0, 0.0}).ok);
  const MotionFrame f = frame(0.6);
  const Vec3 y(0.3, -1.0, 2.0);
  EXPECT_LT((f.nodes[4].local.apply(y) - y).norm(), 1e-12);
  EXPECT_TRUE(sameRigid(f.nodes[4].global, f.nodes[1].global, 1e-12));
}

TEST_F(Controls, ScaleMultipliesRotationAngleAndTranslation) {
  const MotionFrame before = frame(0.6);
  ASSERT_TRUE(apply(ScaleCommand{1, 2.0, -0.5}).ok);
  const MotionFrame after = frame(0.6);
  EXPECT_LT(so3::angleBetween(after.nodes[1].local.R, so3::exp(2.0 * so3::log(before.nodes[1].local.R))), 1e-9);
  EXPECT_GT(so3::log(before.nodes[1].local.R).norm(), 1e-3);
  EXPECT_LT((after.nodes[1].local.T + 0.5 * before.nodes[1].local.T).norm(), 1e-12);
}

TEST_F(Controls, TimeWarpSpeedZeroHoldsAtTimeZero) {
  const MotionFrame zero = frame(0.0);
  ASSERT_TRUE(apply(TimeWarpCommand{2, 0.0, std::nullopt, std::nullopt}).ok);
  for (double t : {0.2, 0.7}) {
    const MotionFrame f = frame(t);
    EXPECT_TRUE(sameRT(f.nodes[2].local, zero.nodes[2].local, 1e-12)) << t;
    // Other nodes still run on scene time.
    EXPECT_FALSE(sameRT(f.nodes[1].local, zero.nodes[1].local, 1e-6));
  }
}

TEST_F(Controls, TimeWarpDelaySpeedAndHold) {
  ASSERT_TRUE(apply(TimeWarpCommand{3, 2.0, 0.1, std::nullopt}).ok);
  // tau = 2 (0.4 - 0.1) = 0.6; node 3 is uc, so its local motion depends on tau alone.
  ControlState plain;
  plain.nodes.resize(6);
  MotionFrame ref;
  engine_->evaluate(0.6, plain, &ref);
  EXPECT_TRUE(sameRT(frame(0.4).nodes[3].local, ref.nodes[3].local, 1e-12));
  // Loop wraps node time: tau = 2 (0.9 - 0.1) = 1.6 -> 0.6.
  EXPECT_TRUE(sameRT(frame(0.9).nodes[3].local, ref.nodes[3].local, 1e-9));
  ASSERT_TRUE(apply(TimeWarpCommand{3, std::nullopt, std::nullopt, 0.6}).ok);
  EXPECT_TRUE(sameRT(frame(0.05).nodes[3].local, ref.nodes[3].local, 1e-12));
  TimeWarpCommand release{3};
  release.releaseHold = true;
  ASSERT_TRUE(apply(release).ok);
  EXPECT_FALSE(controller_.state()->nodes[3].warp.hold.has_value());
}

TEST_F(Controls, TimeWarpOfAParentLeavesChildNetworkOutputsAlone) {
  const MotionFrame before = frame(0.3);
  ASSERT_TRUE(apply(TimeWarpCommand{1, 0.5, 0.2, std::nullopt}).ok);
  const MotionFrame after = frame(0.3);
  for (int c : {2, 3, 4, 5}) EXPECT_TRUE(sameRT(before.nodes[c].local, after.nodes[c].local, 1e-12)) << c;
}

TEST_F(Controls, OffsetsAddExactly) {
  const MotionFrame before = frame(0.45);
  const Vec3 rot(0.1, -0.2, 0.3), pivot(0.01, 0.02, -0.03), trans(0.5, -0.25, 0.125);
  ASSERT_TRUE(apply(OffsetCommand{2, rot, pivot, trans}).ok);
  const MotionFrame after = frame(0.45);
  EXPECT_LT(so3::angleBetween(after.nodes[2].local.R, so3::exp(rot) * before.nodes[2].local.R), 1e-12);
  EXPECT_EQ(after.nodes[2].local.P, before.nodes[2].local.P + pivot);
  EXPECT_EQ(after.nodes[2].local.T, before.nodes[2].local.T + trans);
  // Absolute values: a retried command changes nothing, and unset fields are kept.
  ASSERT_TRUE(apply(OffsetCommand{2, rot, pivot, trans}).ok);
  ASSERT_TRUE(apply(OffsetCommand{2, std::nullopt, std::nullopt, trans}).ok);
  const MotionFrame again = frame(0.45);
  EXPECT_EQ(again.nodes[2].local.T, after.nodes[2].local.T);
  EXPECT_EQ(again.nodes[2].local.P, after.nodes[2].local.P);
  // Children keep R and T; rc grandchild's global follows.
  EXPECT_TRUE(sameRT(before.nodes[5].local, after.nodes[5].local));
  EXPECT_FALSE(sameRigid(before.nodes[5].global, after.nodes[5].global, 1e-6));
}

TEST_F(Controls, ScaleIsAppliedBeforeOffset) {
  const MotionFrame before = frame(0.2);
  const Vec3 trans(0.1, 0.2, 0.3);
  ASSERT_TRUE(apply(ScaleCommand{1, std::nullopt, 0.0}).ok);
  ASSERT_TRUE(apply(OffsetCommand{1, std::nullopt, std::nullopt, trans}).ok);
  EXPECT_LT((frame(0.2).nodes[1].local.T - trans).norm(), 1e-15);
  EXPECT_GT(before.nodes[1].local.T.norm(), 1e-6);
}

TEST_F(Controls, VersionsCountAcceptedCommandsOnly) {
  const uint64_t v0 = controller_.state()->version;
  EXPECT_EQ(apply(FreezeCommand{1, FreezeMode::Rest}).version, v0 + 1);
  EXPECT_EQ(apply(FreezeCommand{1, FreezeMode::Rest}).version, v0 + 2);  // idempotent but still a change event
  const CommandResult bad = apply(FreezeCommand{17, FreezeMode::Rest});
  EXPECT_FALSE(bad.ok);
  EXPECT_EQ(bad.version, v0 + 2);
  EXPECT_EQ(controller_.state()->version, v0 + 2);
}

TEST_F(Controls, BadValuesAreRejectedWholeAndChangeNothing) {
  ASSERT_TRUE(apply(OffsetCommand{2, Vec3(0.1, 0, 0), std::nullopt, std::nullopt}).ok);
  const auto before = controller_.state();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::pair<Command, std::string>> bad = {
      {FreezeCommand{-1, FreezeMode::Rest}, "unknown node"},
      {FreezeCommand{6, FreezeMode::Hold}, "unknown node"},
      {OffsetCommand{2, Vec3(0.2, 0, 0), Vec3(nan, 0, 0), std::nullopt}, "pivot must be finite"},
      {OffsetCommand{2, Vec3(7.0, 0, 0), std::nullopt, std::nullopt}, "offset rot"},
      {OffsetCommand{2, std::nullopt, std::nullopt, Vec3(0, 1e6, 0)}, "offset trans"},
      {ScaleCommand{1, 0.5, inf}, "scale trans must be finite"},
      {ScaleCommand{1, 11.0, std::nullopt}, "outside"},
      {TimeWarpCommand{1, nan, std::nullopt, std::nullopt}, "speed must be finite"},
      {TimeWarpCommand{1, std::nullopt, std::nullopt, 1.5}, "hold"},
      {TimeWarpCommand{1, std::nullopt, -20.0, std::nullopt}, "delay"},
      {ResetCommand{99}, "unknown node"},
      {PlaybackCommand{PlaybackCommand::Kind::Seek, -0.1}, "seek"},
      {PlaybackCommand{PlaybackCommand::Kind::Speed, nan}, "speed"},
      {SelectCommand{"", 0, 0}, "client name"},
      {SelectCommand{"a", 7, -1}, "unknown layer"},
      {SelectCommand{"a", 1, 2}, "not layer 1"},
  };
  for (const auto& [command, needle] : bad) {
    const CommandResult r = apply(command);
    EXPECT_FALSE(r.ok) << needle;
    EXPECT_NE(r.error.find(needle), std::string::npos) << "'" << r.error << "' lacks '" << needle << "'";
    EXPECT_EQ(controller_.state(), before) << needle;  // the very same state object: nothing applied
  }
}

TEST_F(Controls, ResetOneNodeOrAll) {
  ASSERT_TRUE(apply(FreezeCommand{1, FreezeMode::Rest}).ok);
  ASSERT_TRUE(apply(ScaleCommand{2, 3.0, std::nullopt}).ok);
  ASSERT_TRUE(apply(ResetCommand{1}).ok);
  EXPECT_TRUE(controller_.state()->nodes[1].isDefault());
  EXPECT_FALSE(controller_.state()->nodes[2].isDefault());
  ASSERT_TRUE(apply(ResetCommand{}).ok);
  for (const NodeControls& c : controller_.state()->nodes) EXPECT_TRUE(c.isDefault());
}

TEST_F(Controls, PlaybackClock) {
  // Paused at 0.3 by the fixture.
  EXPECT_DOUBLE_EQ(controller_.sceneTime(), 0.3);
  clock_ += 1.0;
  EXPECT_DOUBLE_EQ(controller_.sceneTime(), 0.3);
  ASSERT_TRUE(apply(PlaybackCommand{PlaybackCommand::Kind::Play}).ok);
  clock_ += 0.5;  // duration 2 s: +0.25
  EXPECT_NEAR(controller_.sceneTime(), 0.55, 1e-12);
  ASSERT_TRUE(apply(PlaybackCommand{PlaybackCommand::Kind::Speed, 2.0}).ok);
  clock_ += 0.5;  // +0.5 at double speed
  EXPECT_NEAR(controller_.sceneTime(), 0.05, 1e-12);  // wrapped
  ASSERT_TRUE(apply(PlaybackCommand{PlaybackCommand::Kind::Loop, 0.0}).ok);
  clock_ += 5.0;
  EXPECT_DOUBLE_EQ(controller_.sceneTime(), 1.0);  // once: clamped
  ASSERT_TRUE(apply(PlaybackCommand{PlaybackCommand::Kind::Seek, 0.25}).ok);
  ASSERT_TRUE(apply(PlaybackCommand{PlaybackCommand::Kind::Pause}).ok);
  clock_ += 3.0;
  EXPECT_DOUBLE_EQ(controller_.sceneTime(), 0.25);
}

TEST_F(Controls, SelectionIsPerClient) {
  ASSERT_TRUE(apply(SelectCommand{"alice", 1, 1}).ok);
  ASSERT_TRUE(apply(SelectCommand{"bob", 2, 4}).ok);
  ASSERT_TRUE(apply(SelectCommand{"alice", 2, -1}).ok);
  const auto s = controller_.state();
  ASSERT_EQ(s->selections.size(), 2u);
  EXPECT_EQ(s->selections[0].client, "alice");
  EXPECT_EQ(s->selections[0].layer, 2);
  EXPECT_EQ(s->selections[0].node, -1);
  EXPECT_EQ(s->selections[1].node, 4);
}

TEST_F(Controls, ListenersSeeEveryAcceptedChange) {
  std::vector<uint64_t> seen;
  const int id = controller_.addListener([&](const std::shared_ptr<const ControlState>& s) { seen.push_back(s->version); });
  apply(FreezeCommand{1, FreezeMode::Rest});
  apply(FreezeCommand{100, FreezeMode::Rest});
  apply(ResetCommand{});
  controller_.removeListener(id);
  apply(ResetCommand{});
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[1], seen[0] + 1);
}
