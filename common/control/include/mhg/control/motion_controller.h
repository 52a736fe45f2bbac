#pragma once
// Owns the control state of one scene: validates and applies commands atomically (a
// rejected command changes nothing), bumps the state version on every accepted change,
// runs the playback clock, and notifies listeners. Thread-safe.
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mhg/control/commands.h"
#include "mhg/hierarchy/motion_engine.h"

namespace mhg {

class MotionController {
 public:
  using Clock = std::function<double()>;  // seconds, monotonic
  using Listener = std::function<void(const std::shared_ptr<const ControlState>&)>;

  // `duration`: seconds for scene time 0..1; `extent`: scene size, bounding offsets.
  MotionController(std::shared_ptr<const MotionEngine> engine, double duration, double extent,
                   Clock clock = nullptr);

  const MotionEngine& engine() const { return *engine_; }
  double duration() const { return duration_; }

  CommandResult apply(const Command& command);
  std::shared_ptr<const ControlState> state() const;

  double now() const { return clock_(); }
  double sceneTime() const;
  double sceneTime(const ControlState& s) const;

  // A frame under the current state, at scene time t (or the playback clock's time).
  void frame(double t, MotionFrame* out) const;
  void frameNow(MotionFrame* out) const;

  int addListener(Listener l);
  void removeListener(int id);

 private:
  // Validates `c` against `s` and applies it to `s`; returns an error message or empty.
  std::string applyTo(const Command& c, ControlState& s, double wall) const;

  std::shared_ptr<const MotionEngine> engine_;
  double duration_;
  double extent_;
  Clock clock_;

  mutable std::mutex mutex_;
  std::shared_ptr<const ControlState> state_;
  std::mutex listenerMutex_;
  std::vector<std::pair<int, Listener>> listeners_;
  int nextListener_ = 0;
};

}  // namespace mhg
