#include "state_broadcaster.h"

#include <algorithm>

namespace mhg::server {

void StateBroadcaster::add(StateSink* sink, const std::shared_ptr<const ControlState>& current) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return !pushing_; });
  sinks_.push_back(sink);
  pushRound(lock, {sink}, last_ && last_->version > current->version ? last_ : current);
}

void StateBroadcaster::remove(StateSink* sink) {
  std::unique_lock<std::mutex> lock(mu_);
  sinks_.erase(std::remove(sinks_.begin(), sinks_.end(), sink), sinks_.end());
  if (pushing_ && pusher_ == std::this_thread::get_id()) {
    std::replace(round_.begin(), round_.end(), sink, static_cast<StateSink*>(nullptr));
    return;
  }
  cv_.wait(lock, [&] { return !pushing_ || std::find(round_.begin(), round_.end(), sink) == round_.end(); });
}

void StateBroadcaster::publish(const std::shared_ptr<const ControlState>& state) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return !pushing_; });
  if (last_ && state->version <= last_->version) return;
  last_ = state;
  pushRound(lock, sinks_, state);
}

void StateBroadcaster::pushRound(std::unique_lock<std::mutex>& lock, std::vector<StateSink*> sinks,
                                 const std::shared_ptr<const ControlState>& state) {
  round_ = std::move(sinks);
  pushing_ = true;
  pusher_ = std::this_thread::get_id();
  lock.unlock();
  for (size_t i = 0; i < round_.size(); ++i)
    if (StateSink* sink = round_[i]) sink->pushState(state);
  lock.lock();
  pushing_ = false;
  cv_.notify_all();
}

}  // namespace mhg::server
