#include "interaction.h"

#include <algorithm>
#include <cmath>

#include "mhg/math/so3.h"
#include "mhg/viewer/viewer.h"

namespace mhg::xr {

const char* handName(int hand) { return hand == kLeft ? "left" : "right"; }

Interaction::Interaction(std::string client, InteractionSettings settings)
    : client_(std::move(client)), settings_(settings) {}

void Interaction::syncSelection(const ControlState* state) {
  if (!state) return;
  for (const Selection& s : state->selections)
    if (s.client == client_ && (s.layer != seenLayer_ || s.node != seenNode_)) {
      // Set elsewhere (mhg-ctl under this client's name, or a server restarted): follow it.
      seenLayer_ = layer_ = s.layer;
      seenNode_ = node_ = s.node;
    }
}

void Interaction::select(std::vector<Edit>& out, int layer, int node) {
  layer_ = layer;
  node_ = node;
  seenLayer_ = layer;  // what the server will echo
  seenNode_ = node;
  out.push_back({SelectCommand{client_, layer, node}, ""});
}

std::vector<Edit> Interaction::update(const HandInput (&hands)[kHands], const int (&picked)[kHands],
                                      const net::RemoteScene& scene, const ControlState* state, double dt) {
  std::vector<Edit> out;
  syncSelection(state);
  const MotionTree& tree = scene.tree;
  const int layers = std::max(1, scene.layers);
  if (!tree.contains(node_)) node_ = -1;

  // Both grips: the scene is held, not a node.
  const bool both = hands[kLeft].grab && hands[kRight].grab && hands[kLeft].grip.valid && hands[kRight].grip.valid;
  if (both && !grab_) {
    drag_.reset();
    grab_.emplace();
    grab_->begin(view_, hands[kLeft].grip.position, hands[kRight].grip.position);
  } else if (!both && grab_) {
    grab_.reset();
  }
  if (grab_) view_ = grab_->update(hands[kLeft].grip.position, hands[kRight].grip.position);

  for (int h = 0; h < kHands; ++h) {
    const HandInput& in = hands[h];
    if (in.select && !wasSelecting_[h]) select(out, layer_, viewer::nodeOnLayer(tree, picked[h], layer_));
    if (in.layerUp && layer_ > 0) select(out, layer_ - 1, viewer::nodeOnLayer(tree, node_, layer_ - 1));
    if (in.layerDown) {
      // Past the finest layer it wraps to the root's, for controllers with one layer button.
      const int next = layer_ + 1 < layers ? layer_ + 1 : 0;
      select(out, next, next < layer_ ? viewer::nodeOnLayer(tree, node_, next) : -1);
    }
    if (in.freeze && node_ >= 0) {
      const bool frozen = state && node_ < static_cast<int>(state->nodes.size()) &&
                          state->nodes[node_].freeze != FreezeMode::None;
      out.push_back({FreezeCommand{node_, frozen ? FreezeMode::None : FreezeMode::Hold}, ""});
    }
    // A squeeze on a selected node starts a drag from the node's offset as the server has it.
    if (in.grab && !wasGrabbing_[h] && !grab_ && !drag_ && node_ >= 0 && in.grip.valid) {
      Drag d;
      d.hand = h;
      d.node = node_;
      d.grip0 = in.grip.orientation;
      d.hand0 = in.grip.position;
      d.rot0 = d.trans0 = Vec3::Zero();
      if (state && node_ < static_cast<int>(state->nodes.size())) {
        d.rot0 = state->nodes[node_].offsetRot;
        d.trans0 = state->nodes[node_].offsetTrans;
      }
      drag_ = d;
    }
    wasSelecting_[h] = in.select;
    wasGrabbing_[h] = in.grab;
  }

  if (drag_ && (!hands[drag_->hand].grab || drag_->node != node_)) drag_.reset();
  if (drag_ && hands[drag_->hand].grip.valid) {
    const HandPose& g = hands[drag_->hand].grip;
    // The node's local motion is applied after its parent's (global = A o G_parent), so
    // its offset is in scene coordinates: the hand's travel and turn, seen in the scene.
    const Vec3 moved = view_.vectorToScene(g.position - drag_->hand0);
    const Quat turned = view_.rotationToScene(g.orientation * drag_->grip0.conjugate());
    OffsetCommand c;
    c.node = drag_->node;
    c.trans = drag_->trans0 + moved;
    c.rot = so3::log(turned * so3::exp(drag_->rot0));
    out.push_back({c, "offset"});
  }
  sticks(out, hands, state, dt);
  return out;
}

void Interaction::sticks(std::vector<Edit>& out, const HandInput (&hands)[kHands], const ControlState* state,
                         double dt) {
  // The stick deflected furthest, past the dead zone, on each axis.
  double x = 0.0, y = 0.0;
  for (const HandInput& in : hands) {
    if (std::abs(in.stick.x()) > std::abs(x)) x = in.stick.x();
    if (std::abs(in.stick.y()) > std::abs(y)) y = in.stick.y();
  }
  auto live = [&](double v) {
    return std::abs(v) > settings_.stickDeadzone ? (v - std::copysign(settings_.stickDeadzone, v)) /
                                                       (1.0 - settings_.stickDeadzone)
                                                 : 0.0;
  };
  x = live(x);
  y = live(y);
  const bool hasNode = node_ >= 0 && state && node_ < static_cast<int>(state->nodes.size());
  const double maxSpeed = ControlLimits::kMaxSpeed;
  if (x == 0.0) {
    speed_.reset();
  } else if (hasNode || state) {
    if (!speed_) speed_ = hasNode ? state->nodes[node_].warp.speed : state->playback.speed;
    speed_ = std::clamp(*speed_ + x * settings_.speedRate * dt, -maxSpeed, maxSpeed);
    if (hasNode) {
      TimeWarpCommand c;
      c.node = node_;
      c.speed = *speed_;
      out.push_back({c, "speed"});
    } else {
      out.push_back({PlaybackCommand{PlaybackCommand::Kind::Speed, *speed_}, "speed"});
    }
  }
  if (y == 0.0 || !hasNode) {
    motionScale_.reset();
  } else {
    if (!motionScale_) motionScale_ = state->nodes[node_].scaleRot;
    motionScale_ = std::clamp(*motionScale_ + y * settings_.scaleRate * dt, 0.0, settings_.maxMotionScale);
    ScaleCommand c;
    c.node = node_;
    c.rot = c.trans = *motionScale_;
    out.push_back({c, "scale"});
  }
}

}  // namespace mhg::xr
