#pragma once
// One round of pushes to a set of sinks, made without the owner's lock (a push may call back
// into the owner: a stream whose write fails is finished, and removed, by the push itself).
// The owner guards a PushRound with its mutex and condition variable: begin() and end() under
// the lock, pushAll() with it released, forget() from remove(). Used by the frame scheduler and
// the state broadcaster.
#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace mhg::server {

template <class Sink>
class PushRound {
 public:
  bool pushing() const { return pushing_; }

  // Under the lock: the calling thread is about to push to `sinks`.
  void begin(std::vector<Sink*> sinks) {
    sinks_ = std::move(sinks);
    pushing_ = true;
    pusher_ = std::this_thread::get_id();
  }

  // With the lock released: `push` each sink still in the round, by index and re-read, as a
  // push may remove (and delete) its own sink, which forget() nulls here.
  template <class Push>
  void pushAll(Push push) {
    for (size_t i = 0; i < sinks_.size(); ++i)
      if (Sink* sink = sinks_[i]) push(sink);
  }

  // Under the lock again: the round is over.
  void end(std::condition_variable& cv) {
    pushing_ = false;
    cv.notify_all();
  }

  // Under `lock`, once `sink` has left the owner's set: from inside a push of this round it
  // drops out of the rest of it; from another thread it waits until no push to it is under way.
  void forget(std::unique_lock<std::mutex>& lock, std::condition_variable& cv, Sink* sink) {
    if (pushing_ && pusher_ == std::this_thread::get_id()) {
      std::replace(sinks_.begin(), sinks_.end(), sink, static_cast<Sink*>(nullptr));
      return;
    }
    cv.wait(lock, [&] { return !pushing_ || std::find(sinks_.begin(), sinks_.end(), sink) == sinks_.end(); });
  }

 private:
  std::vector<Sink*> sinks_;
  bool pushing_ = false;
  std::thread::id pusher_;
};

}  // namespace mhg::server
