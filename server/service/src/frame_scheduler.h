#pragma once
// Drives push-mode motion streams. Deadlines sit on a grid per rate (multiples of the
// period on the steady clock), so streams at the same rate fire together and share one
// evaluated frame, serialised once per format (RoundFrame); a stream that cannot keep up is
// skipped, never queued, and a round whose every due stream is congested is not evaluated at
// all. kick() (an accepted command) makes an extra round for every stream at once, so an edit
// reaches every subscriber one evaluation after it is made, not at the next grid slot.
// The lock is held only to pick a round's sinks, never while evaluating or pushing: set() and
// remove() come from gRPC's threads and must not wait behind a scheduler that is behind.
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "mhg/control/motion_controller.h"
#include "mhg/hierarchy/clock.h"
#include "push_round.h"
#include "round_frame.h"

namespace mhg::server {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void pushFrame(RoundFrame& frame) = 0;
  // True while a frame already waits behind the one being written: such a sink takes the
  // round's frame if the round is evaluated for others, but never makes one evaluated.
  virtual bool congested() const { return false; }
  // A round it was due in went unevaluated (it was congested): its client should still see
  // the frame it missed as a gap in seq.
  virtual void skipped() {}
};

class FrameScheduler {
 public:
  // `anchors`: every node's anchor, for the compact encodings; `grid`: the delta frames'.
  FrameScheduler(const MotionController& controller, std::vector<Vec3> anchors, const wire::delta::Grid& grid);
  ~FrameScheduler();

  // Pushes to `sink` at `rateHz`: a new sink at once, then on the rate's grid; rate 0 removes it.
  void set(FrameSink* sink, double rateHz);
  // Once it returns, `sink` is never pushed to again (it waits for a round pushing to it to
  // end). Safe to call from inside pushFrame (a stream whose client went away can be
  // finished, and removed, by the push itself).
  void remove(FrameSink* sink);
  // An extra round for every sink now (the state changed), off the grid.
  void kick();
  void stop();

  const std::vector<Vec3>& anchors() const { return anchors_; }
  uint64_t framesEvaluated() const;
  // Rounds not evaluated because every sink due in them was congested.
  uint64_t roundsSkipped() const;

 private:
  struct Entry {
    FrameSink* sink;
    double period;
    double next;  // steady-clock seconds
  };
  void run();
  void eraseLocked(FrameSink* sink);

  const MotionController& controller_;
  const std::vector<Vec3> anchors_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Entry> entries_;
  PushRound<FrameSink> round_;
  DeltaHistory history_;  // the scheduler's thread only
  uint64_t roundId_ = 0;  // the scheduler's thread only
  bool stop_ = false;
  bool kicked_ = false;
  uint64_t evaluated_ = 0, skipped_ = 0;
  std::thread thread_;
};

}  // namespace mhg::server
