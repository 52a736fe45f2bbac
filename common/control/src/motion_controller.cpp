#include "mhg/control/motion_controller.h"

#include <chrono>

#include "mhg/control/command_table.h"
#include "mhg/hierarchy/clock.h"

namespace mhg {
namespace {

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

double MotionController::sceneTime(const ControlState& s) const {
  return playbackTime(s.playback, clock_(), duration_);
}
double MotionController::sceneTime() const { return sceneTime(*state()); }

void MotionController::frame(double t, MotionFrame* out) const { engine_->evaluate(t, *state(), out); }

void MotionController::frameNow(MotionFrame* out) const {
  auto s = state();
  engine_->evaluate(sceneTime(*s), *s, out);
}

CommandResult MotionController::apply(const Command& command, const std::string& author) {
  return applyAt(command, clock_(), author);
}

void MotionController::setRecorder(Recorder recorder) {
  std::lock_guard<std::mutex> applying(applyMutex_);
  recorder_ = std::move(recorder);
}

bool MotionController::restore(const ControlState& state) {
  if (static_cast<int>(state.nodes.size()) != engine_->tree().size()) return false;
  std::lock_guard<std::mutex> applying(applyMutex_);
  auto next = std::make_shared<const ControlState>(state);
  std::lock_guard<std::mutex> lock(mutex_);
  state_ = std::move(next);
  return true;
}

CommandResult MotionController::applyAt(const Command& command, double wall, const std::string& author) {
  CommandResult result;
  std::shared_ptr<const ControlState> published;
  {
    // Commands go one at a time (versions and the journal in one order); readers of the
    // state take mutex_ only to copy the pointer, so a journal's flush never holds up a frame.
    std::lock_guard<std::mutex> applying(applyMutex_);
    const std::shared_ptr<const ControlState> current = state();
    auto next = std::make_shared<ControlState>(*current);
    result.error = applyTo(command, *next, wall, author);
    if (result.error.empty() && recorder_) result.error = recorder_(command, wall, current->version + 1, author);
    if (!result.error.empty()) {
      result.version = current->version;
      return result;
    }
    next->version = current->version + 1;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      state_ = next;
    }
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

std::string MotionController::applyTo(const Command& command, ControlState& s, double wall,
                                     const std::string& author) const {
  const MotionTree& tree = engine_->tree();
  const SceneLimits scene{tree.size(), tree.layerCount(), extent_};
  if (std::string e = validate(command, &scene); !e.empty()) return e;

  // Every field is in range; what is left are the checks between fields and the state.
  struct Visitor {
    const MotionController& self;
    ControlState& s;
    double wall;
    const MotionTree& tree;
    const std::string& author;

    // The node an edit changes, marked as the author's.
    NodeControls& edited(int node) const {
      NodeControls& n = s.nodes[node];
      n.editedBy = author;
      return n;
    }

    std::string operator()(const SelectCommand& c) const {
      if (c.node != -1 && tree.node(c.node).layer != c.layer)
        return "node " + std::to_string(c.node) + " is on layer " + std::to_string(tree.node(c.node).layer) +
               ", not layer " + std::to_string(c.layer);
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
      NodeControls& n = edited(c.node);
      if (c.mode == FreezeMode::Hold && n.freeze != FreezeMode::Hold) {
        const double t = playbackTime(s.playback, wall, self.duration_);
        n.held = self.engine_->learnedPrediction(c.node, nodeTime(n.warp, t, s.playback.loop));
      }
      n.freeze = c.mode;
      return {};
    }
    std::string operator()(const OffsetCommand& c) const {
      NodeControls& n = edited(c.node);
      if (c.rot) n.offsetRot = *c.rot;
      if (c.pivot) n.offsetPivot = *c.pivot;
      if (c.trans) n.offsetTrans = *c.trans;
      return {};
    }
    std::string operator()(const ScaleCommand& c) const {
      NodeControls& n = edited(c.node);
      if (c.rot) n.scaleRot = *c.rot;
      if (c.trans) n.scaleTrans = *c.trans;
      return {};
    }
    std::string operator()(const TimeWarpCommand& c) const {
      if (c.hold && c.releaseHold) return "time-warp cannot both set and release a hold";
      TimeWarp& w = edited(c.node).warp;
      if (c.speed) w.speed = *c.speed;
      if (c.delay) w.delay = *c.delay;
      if (c.hold) w.hold = *c.hold;
      if (c.releaseHold) w.hold.reset();
      return {};
    }
    std::string operator()(const ResetCommand& c) const {
      NodeControls fresh;
      fresh.editedBy = author;
      if (c.node == -1) {
        for (NodeControls& n : s.nodes) n = fresh;
        return {};
      }
      s.nodes[c.node] = fresh;
      return {};
    }
    std::string operator()(const PlaybackCommand& c) const {
      Playback& p = s.playback;
      p.editedBy = author;
      using K = PlaybackCommand::Kind;
      switch (c.kind) {
        case K::Play:
        case K::Pause:
          reanchor(p, wall, self.duration_);
          p.playing = c.kind == K::Play;
          return {};
        case K::Seek:
          p.anchorTime = c.value;
          p.anchorWall = wall;
          return {};
        case K::Speed:
          reanchor(p, wall, self.duration_);
          p.speed = c.value;
          return {};
        case K::Loop:
          reanchor(p, wall, self.duration_);
          p.loop = c.value != 0.0;
          return {};
      }
      return "unknown playback command";
    }
  };
  return std::visit(Visitor{*this, s, wall, tree, author}, command);
}

}  // namespace mhg
