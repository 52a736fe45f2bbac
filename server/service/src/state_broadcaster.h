#pragma once
// Fans accepted control states out to every watching stream. Like the frame scheduler it
// pushes without holding its lock (a push may finish a stream whose client went away, and that
// stream's OnDone removes it, on the publishing thread), and a stream never gets a state older
// than one it already has: two commands accepted at once may be published out of order.
#include <condition_variable>
#include <memory>
#include <mutex>
#include <vector>

#include "mhg/hierarchy/controls.h"
#include "push_round.h"

namespace mhg::server {

class StateSink {
 public:
  virtual ~StateSink() = default;
  virtual void pushState(const std::shared_ptr<const ControlState>& state) = 0;
};

class StateBroadcaster {
 public:
  // Adds `sink` and pushes it the newer of `current` and the last published state, before any
  // later publish reaches it.
  void add(StateSink* sink, const std::shared_ptr<const ControlState>& current);
  // Once it returns, `sink` is never pushed to again (it waits for a push to it to end); safe
  // from inside that sink's pushState.
  void remove(StateSink* sink);
  // Pushes `state` to every sink, unless a newer state has been published already.
  void publish(const std::shared_ptr<const ControlState>& state);

 private:
  // Pushes `state` to `sinks` with the lock released; one round at a time.
  void pushRound(std::unique_lock<std::mutex>& lock, std::vector<StateSink*> sinks,
                 const std::shared_ptr<const ControlState>& state);

  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<StateSink*> sinks_;
  PushRound<StateSink> round_;
  std::shared_ptr<const ControlState> last_;  // the newest state published
};

}  // namespace mhg::server
