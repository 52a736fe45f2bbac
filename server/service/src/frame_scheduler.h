#pragma once
// Drives push-mode motion streams. Deadlines sit on a grid per rate (multiples of the
// period on the steady clock), so streams at the same rate fire together and share one
// evaluated frame; a stream that cannot keep up is skipped, never queued. The lock is held
// only to pick a round's sinks, never while evaluating or pushing: set() and remove() come
// from gRPC's threads and must not wait behind a scheduler that is behind schedule.
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "mhg/control/motion_controller.h"
#include "mhg/hierarchy/clock.h"
#include "push_round.h"

namespace mhg::server {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void pushFrame(const MotionFrame& frame, int64_t serverTimeUs) = 0;
};

class FrameScheduler {
 public:
  explicit FrameScheduler(const MotionController& controller);
  ~FrameScheduler();

  // Pushes to `sink` at `rateHz` from the next grid slot on; rate 0 removes it.
  void set(FrameSink* sink, double rateHz);
  // Once it returns, `sink` is never pushed to again (it waits for a round pushing to it to
  // end). Safe to call from inside pushFrame (a stream whose client went away can be
  // finished, and removed, by the push itself).
  void remove(FrameSink* sink);
  void stop();

  uint64_t framesEvaluated() const;

 private:
  struct Entry {
    FrameSink* sink;
    double period;
    double next;  // steady-clock seconds
  };
  void run();
  void eraseLocked(FrameSink* sink);

  const MotionController& controller_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Entry> entries_;
  PushRound<FrameSink> round_;
  bool stop_ = false;
  uint64_t evaluated_ = 0;
  std::thread thread_;
};

}  // namespace mhg::server
