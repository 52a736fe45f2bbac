// The VR client's controls without a headset: the stage placement of the scene, the
// two-hand grab, and what trigger, squeeze, sticks and buttons turn into.
#include <gtest/gtest.h>

#include <variant>

#include "frame_log.h"
#include "interaction.h"
#include "mhg/math/so3.h"
#include "stage_view.h"

namespace mhg::xr {
namespace {

// root (layer 0) -> arm (1) -> hand (2); root -> leg (1).
net::RemoteScene threeLayers() {
  net::RemoteScene s;
  std::vector<MotionNode> nodes(4);
  const char* names[] = {"root", "arm", "hand", "leg"};
  const int parents[] = {-1, 0, 1, 0}, layers[] = {0, 1, 2, 1};
  for (int i = 0; i < 4; ++i) {
    nodes[i].id = i;
    nodes[i].parent = parents[i];
    nodes[i].layer = layers[i];
    nodes[i].edge = i == 0 ? EdgeType::Root : EdgeType::Rigid;
    nodes[i].name = names[i];
  }
  s.tree = MotionTree(nodes);
  s.layers = 3;
  s.boundsMin = Vec3(-1, -1, 0);
  s.boundsMax = Vec3(1, 1, 2);
  return s;
}

ControlState stateFor(const net::RemoteScene& s) {
  ControlState st;
  st.nodes.resize(s.tree.size());
  return st;
}

template <class T>
std::vector<T> commandsOf(const std::vector<Edit>& edits) {
  std::vector<T> out;
  for (const Edit& e : edits)
    if (const T* c = std::get_if<T>(&e.command)) out.push_back(*c);
  return out;
}

TEST(StageView, StandsTheSceneUprightInFrontOfTheViewer) {
  const StageView v = StageView::fitting(Vec3(-1, -1, 0), Vec3(1, 1, 2), 0.6, Vec3(0, 1.3, -0.8));
  EXPECT_NEAR(v.scale, 0.3, 1e-12);
  EXPECT_TRUE(v.toStage(Vec3(0, 0, 1)).isApprox(Vec3(0, 1.3, -0.8), 1e-12)) << "the box's centre";
  // Scene up (+z) is stage up (+y); scene +x stays stage +x.
  EXPECT_TRUE(v.vectorToScene(Vec3(0, 0.3, 0)).isApprox(Vec3(0, 0, 1), 1e-12));
  EXPECT_TRUE(v.vectorToScene(Vec3(0.3, 0, 0)).isApprox(Vec3(1, 0, 0), 1e-12));
  const Vec3 p(0.3, -0.2, 0.7);
  EXPECT_TRUE(v.toScene(v.toStage(p)).isApprox(p, 1e-12));
}

TEST(StageView, TwoHandsMoveTurnAndScaleTheScene) {
  const StageView v = StageView::fitting(Vec3(-1, -1, 0), Vec3(1, 1, 2));
  TwoHandGrab grab;
  const Vec3 l(-0.2, 1.2, -0.5), r(0.2, 1.2, -0.5);
  grab.begin(v, l, r);
  EXPECT_TRUE(grab.update(l, r).toStage(Vec3(0.5, 0.5, 0.5)).isApprox(v.toStage(Vec3(0.5, 0.5, 0.5)), 1e-12))
      << "hands still: nothing moves";
  // Hands twice as far apart about the same middle: twice the size, the middle fixed.
  const StageView big = grab.update(Vec3(-0.4, 1.2, -0.5), Vec3(0.4, 1.2, -0.5));
  EXPECT_NEAR(big.scale, 2 * v.scale, 1e-12);
  const Vec3 middle(0, 1.2, -0.5);
  EXPECT_TRUE(big.toStage(v.toScene(middle)).isApprox(middle, 1e-12));
  // Both hands 10 cm up: the scene 10 cm up.
  const StageView up = grab.update(l + Vec3(0, 0.1, 0), r + Vec3(0, 0.1, 0));
  EXPECT_TRUE((up.toStage(Vec3(1, 0, 0)) - v.toStage(Vec3(1, 0, 0))).isApprox(Vec3(0, 0.1, 0), 1e-12));
  // The hand-to-hand line turned 90 degrees about the vertical: so is the scene.
  const StageView turned = grab.update(Vec3(0, 1.2, -0.3), Vec3(0, 1.2, -0.7));
  const Vec3 d0 = v.toStage(Vec3(1, 0, 0)) - v.toStage(Vec3::Zero());
  const Vec3 d1 = turned.toStage(Vec3(1, 0, 0)) - turned.toStage(Vec3::Zero());
  EXPECT_TRUE(d1.isApprox(Vec3(0, 0, -d0.x()), 1e-9)) << d1.transpose();
}

TEST(Interaction, TheTriggerSelectsWhatTheRayHitsOnTheCurrentLayer) {
  const net::RemoteScene scene = threeLayers();
  ControlState state = stateFor(scene);
  Interaction in("xr");
  HandInput hands[kHands];
  int picked[kHands] = {-1, 2};  // the right ray is on "hand"
  EXPECT_TRUE(in.update(hands, picked, scene, &state, 0.01).empty()) << "nothing pressed, nothing sent";
  hands[kRight].layerDown = true;  // layer 0 -> 1
  auto sel = commandsOf<SelectCommand>(in.update(hands, picked, scene, &state, 0.01));
  ASSERT_EQ(sel.size(), 1u);
  EXPECT_EQ(sel[0].layer, 1);
  EXPECT_EQ(sel[0].node, -1);
  hands[kRight].layerDown = false;
  hands[kRight].select = true;
  sel = commandsOf<SelectCommand>(in.update(hands, picked, scene, &state, 0.01));
  ASSERT_EQ(sel.size(), 1u);
  EXPECT_EQ(sel[0].client, "xr");
  EXPECT_EQ(sel[0].layer, 1);
  EXPECT_EQ(sel[0].node, 1) << "the hand's ancestor on layer 1: the arm";
  EXPECT_TRUE(commandsOf<SelectCommand>(in.update(hands, picked, scene, &state, 0.01)).empty()) << "held, not pressed";
  hands[kRight].select = false;
  in.update(hands, picked, scene, &state, 0.01);
  picked[kRight] = -1;
  hands[kRight].select = true;
  sel = commandsOf<SelectCommand>(in.update(hands, picked, scene, &state, 0.01));
  ASSERT_EQ(sel.size(), 1u);
  EXPECT_EQ(sel[0].node, -1) << "pointing at nothing deselects";
}

TEST(Interaction, LayerButtonsKeepTheSelectionsAncestorGoingUpAndWrapGoingDown) {
  const net::RemoteScene scene = threeLayers();
  ControlState state = stateFor(scene);
  state.selections.push_back({"xr", 2, 2});  // set elsewhere: followed
  Interaction in("xr");
  HandInput hands[kHands];
  const int picked[kHands] = {-1, -1};
  in.update(hands, picked, scene, &state, 0.01);
  EXPECT_EQ(in.layer(), 2);
  EXPECT_EQ(in.selected(), 2);
  hands[kLeft].layerUp = true;
  auto sel = commandsOf<SelectCommand>(in.update(hands, picked, scene, &state, 0.01));
  ASSERT_EQ(sel.size(), 1u);
  EXPECT_EQ(sel[0].layer, 1);
  EXPECT_EQ(sel[0].node, 1);
  hands[kLeft].layerUp = false;
  hands[kLeft].layerDown = true;
  in.update(hands, picked, scene, &state, 0.01);  // 1 -> 2
  sel = commandsOf<SelectCommand>(in.update(hands, picked, scene, &state, 0.01));  // 2 -> wraps to 0
  ASSERT_EQ(sel.size(), 1u);
  EXPECT_EQ(sel[0].layer, 0);
}

TEST(Interaction, SqueezeAndDragOffsetsTheSelectedNodeInSceneCoordinates) {
  const net::RemoteScene scene = threeLayers();
  ControlState state = stateFor(scene);
  state.selections.push_back({"xr", 1, 3});
  state.nodes[3].offsetTrans = Vec3(0.5, 0, 0);  // an earlier edit: the drag adds to it
  Interaction in("xr");
  in.setView(StageView::fitting(scene.boundsMin, scene.boundsMax, 0.6));
  const double s = in.view().scale;
  HandInput hands[kHands];
  const int picked[kHands] = {-1, -1};
  hands[kRight].grip.valid = true;
  hands[kRight].grip.position = Vec3(0.2, 1.2, -0.4);
  in.update(hands, picked, scene, &state, 0.01);
  hands[kRight].grab = true;
  in.update(hands, picked, scene, &state, 0.01);
  EXPECT_TRUE(in.dragging());
  // 10 cm along stage +x, and a 30 degree turn of the wrist about stage +y (up).
  hands[kRight].grip.position += Vec3(0.1, 0, 0);
  hands[kRight].grip.orientation = Quat(Eigen::AngleAxisd(0.5236, Vec3::UnitY()));
  const auto offsets = commandsOf<OffsetCommand>(in.update(hands, picked, scene, &state, 0.01));
  ASSERT_EQ(offsets.size(), 1u);
  EXPECT_EQ(offsets[0].node, 3);
  ASSERT_TRUE(offsets[0].trans && offsets[0].rot);
  EXPECT_TRUE(offsets[0].trans->isApprox(Vec3(0.5 + 0.1 / s, 0, 0), 1e-9)) << offsets[0].trans->transpose();
  // Stage up is scene +z: the turn is about the scene's vertical.
  EXPECT_TRUE(offsets[0].rot->isApprox(Vec3(0, 0, 0.5236), 1e-9)) << offsets[0].rot->transpose();
  EXPECT_FALSE(offsets[0].pivot) << "about the node's own pivot";
  hands[kRight].grab = false;
  EXPECT_TRUE(commandsOf<OffsetCommand>(in.update(hands, picked, scene, &state, 0.01)).empty());
  EXPECT_FALSE(in.dragging());
}

TEST(Interaction, BothGripsHoldTheSceneNotTheNode) {
  const net::RemoteScene scene = threeLayers();
  ControlState state = stateFor(scene);
  state.selections.push_back({"xr", 1, 3});
  Interaction in("xr");
  in.setView(StageView::fitting(scene.boundsMin, scene.boundsMax, 0.6));
  const double s = in.view().scale;
  HandInput hands[kHands];
  const int picked[kHands] = {-1, -1};
  for (int h = 0; h < kHands; ++h) {
    hands[h].grip.valid = true;
    hands[h].grip.position = Vec3(h ? 0.2 : -0.2, 1.2, -0.4);
    hands[h].grab = true;
  }
  in.update(hands, picked, scene, &state, 0.01);
  EXPECT_TRUE(in.grabbing());
  hands[kLeft].grip.position.x() = -0.4;
  hands[kRight].grip.position.x() = 0.4;
  const auto edits = in.update(hands, picked, scene, &state, 0.01);
  EXPECT_TRUE(commandsOf<OffsetCommand>(edits).empty()) << "a view transform, not an edit";
  EXPECT_NEAR(in.view().scale, 2 * s, 1e-12);
}

TEST(Interaction, SticksSetSpeedAndMotionScaleAndTheButtonFreezes) {
  const net::RemoteScene scene = threeLayers();
  ControlState state = stateFor(scene);
  Interaction in("xr");
  HandInput hands[kHands];
  const int picked[kHands] = {-1, -1};
  // No selection: the stick's x is the playback speed, from the state's.
  hands[kLeft].stick = Eigen::Vector2d(1.0, 0.0);
  auto play = commandsOf<PlaybackCommand>(in.update(hands, picked, scene, &state, 0.5));
  ASSERT_EQ(play.size(), 1u);
  EXPECT_EQ(play[0].kind, PlaybackCommand::Kind::Speed);
  EXPECT_NEAR(play[0].value, 1.5, 1e-12);
  hands[kLeft].stick = Eigen::Vector2d(0.1, 0.0);  // inside the dead zone
  EXPECT_TRUE(in.update(hands, picked, scene, &state, 0.5).empty());

  state.selections.push_back({"xr", 1, 1});
  state.nodes[1].warp.speed = 2.0;
  hands[kRight].stick = Eigen::Vector2d(-0.6, 0.6);
  std::vector<Edit> edits;
  for (int i = 0; i < 10; ++i) edits = in.update(hands, picked, scene, &state, 0.1);
  const auto warp = commandsOf<TimeWarpCommand>(edits);
  const auto scale = commandsOf<ScaleCommand>(edits);
  ASSERT_EQ(warp.size(), 1u);
  ASSERT_EQ(scale.size(), 1u);
  EXPECT_EQ(warp[0].node, 1);
  EXPECT_NEAR(*warp[0].speed, 2.0 - 0.5, 1e-9) << "one second at 0.6: (0.6 - 0.2) / 0.8 units";
  EXPECT_NEAR(*scale[0].rot, 1.5, 1e-9);
  EXPECT_NEAR(*scale[0].trans, 1.5, 1e-9);
  for (const Edit& e : edits) EXPECT_FALSE(e.key.empty()) << "continuous: a newer one replaces an unsent one";

  hands[kRight].stick.setZero();
  hands[kRight].freeze = true;
  auto freeze = commandsOf<FreezeCommand>(in.update(hands, picked, scene, &state, 0.1));
  ASSERT_EQ(freeze.size(), 1u);
  EXPECT_EQ(freeze[0].mode, FreezeMode::Hold);
  state.nodes[1].freeze = FreezeMode::Hold;
  freeze = commandsOf<FreezeCommand>(in.update(hands, picked, scene, &state, 0.1));
  ASSERT_EQ(freeze.size(), 1u);
  EXPECT_EQ(freeze[0].mode, FreezeMode::None) << "pressed again: unfrozen";
}

TEST(FrameLog, QuantilesAreNearestRank) {
  EXPECT_EQ(quantile({}, 0.5), 0.0);
  EXPECT_EQ(quantile({3, 1, 2, 4}, 0.5), 2.0);
  EXPECT_EQ(quantile({3, 1, 2, 4}, 0.99), 4.0);
  EXPECT_EQ(quantile({3, 1, 2, 4}, 0.0), 1.0);
}

}  // namespace
}  // namespace mhg::xr
