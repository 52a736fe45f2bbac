#include "mhg/hierarchy/motion_controller.h"

#include <chrono>
#include <cmath>

namespace mhg {
namespace {

double steadySeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

std::string checkFinite(const char* what, double v) {
  if (!std::isfinite(v)) return std::string(what) + " must be finite";
  return {};
}

std::string checkRange(const char* what, double v, double lo, double hi) {
  if (std::string e = checkFinite(what, v); !e.empty()) return e;
  if (v < lo || v > hi)
    return std::string(what) + " " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "]";
  return {};
}

std::string checkVector(const char* what, const Vec3& v, double maxNorm) {
  if (!v.allFinite()) return std::string(what) + " must be finite";
  if (v.norm() > maxNorm) return std::string(what) + " has length " + std::to_string(v.norm()) + " above " +
                                 std::to_string(maxNorm);
  return {};
}

// Re-anchors the playback clock at `wall`, so later changes start from the current time.
void reanchor(Playback& p, double wall, double duration) {
  p.anchorTime = playbackTime(p, wall, duration);
  p.anchorWall = wall;
}

}  // namespace

MotionController::MotionController(std::shared_ptr<const MotionEngine> engine, double duration, double extent,
                                   Clock clock)
    : engine_(std::move(engine)),
      duration_(duration),
      extent_(extent),
      clock_(clock ? std::move(clock) : Clock(steadySeconds)) {
  auto s = std::make_shared<ControlState>();
  s->nodes.resize(engine_->tree().size());
  s->playback.anchorWall = clock_();
  state_ = std::move(s);
}

std::shared_ptr<const ControlState> MotionController::state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

double MotionController::sceneTime(const ControlState& s) const { return playbackTime(s.playback, clock_(), duration_); }
double MotionController::sceneTime() const { return sceneTime(*state()); }

void MotionController::frame(double t, MotionFrame* out) const { engine_->evaluate(t, *state(), out); }

void MotionController::frameNow(MotionFrame* out) const {
  auto s = state();
  engine_->evaluate(sceneTime(*s), *s, out);
}

CommandResult MotionController::apply(const Command& command) {
  CommandResult result;
  std::shared_ptr<const ControlState> published;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto next = std::make_shared<ControlState>(*state_);
    result.error = applyTo(command, *next, clock_());
    if (!result.error.empty()) {
      result.version = state_->version;
      return result;
    }
    next->version = state_->version + 1;
    state_ = next;
    published = next;
    result.ok = true;
    result.version = next->version;
  }
  std::lock_guard<std::mutex> lock(listenerMutex_);
  for (auto& [id, listener] : listeners_) listener(published);
  return result;
}

int MotionController::addListener(Listener l) {
  std::lock_guard<std::mutex> lock(listenerMutex_);
  listeners_.emplace_back(nextListener_, std::move(l));
  return nextListener_++;
}

void MotionController::removeListener(int id) {
  std::lock_guard<std::mutex> lock(listenerMutex_);
  for (auto it = listeners_.begin(); it != listeners_.end(); ++it)
    if (it->first == id) {
      listeners_.erase(it);
      return;
    }
}

std::string MotionController::applyTo(const Command& command, ControlState& s, double wall) const {
  const MotionTree& tree = engine_->tree();
  auto checkNode = [&](int node) -> std::string {
    if (!tree.contains(node))
      return "unknown node " + std::to_string(node) + " (the scene has nodes 0.." + std::to_string(tree.size() - 1) + ")";
    return {};
  };
  const double maxLength = ControlLimits::kMaxExtentFactor * extent_;

  struct Visitor {
    const MotionController& self;
    ControlState& s;
    double wall;
    const MotionTree& tree;
    decltype(checkNode)& node;
    double maxLength;

    std::string operator()(const SelectCommand& c) const {
      if (c.client.empty() || c.client.size() > ControlLimits::kMaxClientName)
        return "client name must have 1.." + std::to_string(ControlLimits::kMaxClientName) + " characters";
      if (c.layer < 0 || c.layer >= tree.layerCount())
        return "unknown layer " + std::to_string(c.layer) + " (the scene has layers 0.." +
               std::to_string(tree.layerCount() - 1) + ")";
      if (c.node != -1) {
        if (std::string e = node(c.node); !e.empty()) return e;
        if (tree.node(c.node).layer != c.layer)
          return "node " + std::to_string(c.node) + " is on layer " + std::to_string(tree.node(c.node).layer) +
                 ", not layer " + std::to_string(c.layer);
      }
      for (Selection& sel : s.selections)
        if (sel.client == c.client) {
          sel.layer = c.layer;
          sel.node = c.node;
          return {};
        }
      s.selections.push_back({c.client, c.layer, c.node});
      return {};
    }
    std::string operator()(const FreezeCommand& c) const {
      if (std::string e = node(c.node); !e.empty()) return e;
      NodeControls& n = s.nodes[c.node];
      if (c.mode == FreezeMode::Hold && n.freeze != FreezeMode::Hold) {
        const double t = playbackTime(s.playback, wall, self.duration_);
        n.held = self.engine_->learnedPrediction(c.node, nodeTime(n.warp, t, s.playback.loop));
      }
      n.freeze = c.mode;
      return {};
    }
    std::string operator()(const OffsetCommand& c) const {
      if (std::string e = node(c.node); !e.empty()) return e;
      if (c.rot)
        if (std::string e = checkVector("offset rot", *c.rot, ControlLimits::kMaxRotation); !e.empty()) return e;
      if (c.pivot)
        if (std::string e = checkVector("offset pivot", *c.pivot, maxLength); !e.empty()) return e;
      if (c.trans)
        if (std::string e = checkVector("offset trans", *c.trans, maxLength); !e.empty()) return e;
      NodeControls& n = s.nodes[c.node];
      if (c.rot) n.offsetRot = *c.rot;
      if (c.pivot) n.offsetPivot = *c.pivot;
      if (c.trans) n.offsetTrans = *c.trans;
      return {};
    }
    std::string operator()(const ScaleCommand& c) const {
      if (std::string e = node(c.node); !e.empty()) return e;
      const double m = ControlLimits::kMaxScale;
      if (c.rot)
        if (std::string e = checkRange("scale rot", *c.rot, -m, m); !e.empty()) return e;
      if (c.trans)
        if (std::string e = checkRange("scale trans", *c.trans, -m, m); !e.empty()) return e;
      NodeControls& n = s.nodes[c.node];
      if (c.rot) n.scaleRot = *c.rot;
      if (c.trans) n.scaleTrans = *c.trans;
      return {};
    }
    std::string operator()(const TimeWarpCommand& c) const {
      if (std::string e = node(c.node); !e.empty()) return e;
      if (c.speed)
        if (std::string e = checkRange("time-warp speed", *c.speed, -ControlLimits::kMaxSpeed, ControlLimits::kMaxSpeed);
            !e.empty())
          return e;
      if (c.delay)
        if (std::string e = checkRange("time-warp delay", *c.delay, -ControlLimits::kMaxDelay, ControlLimits::kMaxDelay);
            !e.empty())
          return e;
      if (c.hold)
        if (std::string e = checkRange("time-warp hold", *c.hold, 0.0, 1.0); !e.empty()) return e;
      if (c.hold && c.releaseHold) return "time-warp cannot both set and release a hold";
      TimeWarp& w = s.nodes[c.node].warp;
      if (c.speed) w.speed = *c.speed;
      if (c.delay) w.delay = *c.delay;
      if (c.hold) w.hold = *c.hold;
      if (c.releaseHold) w.hold.reset();
      return {};
    }
    std::string operator()(const ResetCommand& c) const {
      if (c.node == -1) {
        for (NodeControls& n : s.nodes) n = NodeControls();
        return {};
      }
      if (std::string e = node(c.node); !e.empty()) return e;
      s.nodes[c.node] = NodeControls();
      return {};
    }
    std::string operator()(const PlaybackCommand& c) const {
      Playback& p = s.playback;
      using K = PlaybackCommand::Kind;
      switch (c.kind) {
        case K::Play:
        case K::Pause:
          reanchor(p, wall, self.duration_);
          p.playing = c.kind == K::Play;
          return {};
        case K::Seek:
          if (std::string e = checkRange("seek time", c.value, 0.0, 1.0); !e.empty()) return e;
          p.anchorTime = c.value;
          p.anchorWall = wall;
          return {};
        case K::Speed:
          if (std::string e = checkRange("playback speed", c.value, -ControlLimits::kMaxSpeed, ControlLimits::kMaxSpeed);
              !e.empty())
            return e;
          reanchor(p, wall, self.duration_);
          p.speed = c.value;
          return {};
        case K::Loop:
          if (std::string e = checkFinite("loop flag", c.value); !e.empty()) return e;
          reanchor(p, wall, self.duration_);
          p.loop = c.value != 0.0;
          return {};
      }
      return "unknown playback command";
    }
  };
  return std::visit(Visitor{*this, s, wall, tree, checkNode, maxLength}, command);
}

}  // namespace mhg
