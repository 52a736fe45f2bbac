#include "state_broadcaster.h"

#include <algorithm>

namespace mhg::server {

void StateBroadcaster::add(StateSink* sink, const std::shared_ptr<const ControlState>& current) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return !round_.pushing(); });
  sinks_.push_back(sink);
  pushRound(lock, {sink}, last_ && last_->version > current->version ? last_ : current);
}

void StateBroadcaster::remove(StateSink* sink) {
  std::unique_lock<std::mutex> lock(mu_);
  sinks_.erase(std::remove(sinks_.begin(), sinks_.end(), sink), sinks_.end());
  round_.forget(lock, cv_, sink);
}

void StateBroadcaster::publish(const std::shared_ptr<const ControlState>& state) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return !round_.pushing(); });
  if (last_ && state->version <= last_->version) return;
  last_ = state;
  pushRound(lock, sinks_, state);
}

void StateBroadcaster::pushRound(std::unique_lock<std::mutex>& lock, std::vector<StateSink*> sinks,
                                 const std::shared_ptr<const ControlState>& state) {
  round_.begin(std::move(sinks));
  lock.unlock();
  round_.pushAll([&](StateSink* sink) { sink->pushState(state); });
  lock.lock();
  round_.end(cv_);
}

}  // namespace mhg::server
