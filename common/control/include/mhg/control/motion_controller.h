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

  // `author` is who sent it (a token's holder, or the peer without tokens); the nodes and the
  // playback it changes record it as their editedBy.
  CommandResult apply(const Command& command, const std::string& author = {});
  // Applies as at clock second `wall` instead of now (a journal's replay).
  CommandResult applyAt(const Command& command, double wall, const std::string& author = {});
  // Called for every accepted command, one at a time in version order, before the new
  // state is published (readers are not held up), with the clock second it was applied at and its version. An error it returns
  // rejects the command (nothing changes): the journal's hook.
  using Recorder =
      std::function<std::string(const Command& command, double wall, uint64_t version, const std::string& author)>;
  void setRecorder(Recorder recorder);
  // Replaces the whole state, version included (a journal's snapshot at start). False, and
  // nothing changes, when it does not have one control per node.
  bool restore(const ControlState& state);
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
  std::string applyTo(const Command& c, ControlState& s, double wall, const std::string& author) const;

  std::shared_ptr<const MotionEngine> engine_;
  double duration_;
  double extent_;
  Clock clock_;

  std::mutex applyMutex_;  // one command at a time; guards recorder_
  Recorder recorder_;
  mutable std::mutex mutex_;  // guards state_ (held only to read or swap the pointer)
  std::shared_ptr<const ControlState> state_;
  std::mutex listenerMutex_;
  std::vector<std::pair<int, Listener>> listeners_;
  int nextListener_ = 0;
};

}  // namespace mhg
