#pragma once
// What every handler of the service shares.
#include <memory>
#include <mutex>
#include <vector>

#include "frame_scheduler.h"
#include "mhg/server/model_store.h"

namespace mhg::server {

class StateSink {
 public:
  virtual ~StateSink() = default;
  virtual void pushState(const std::shared_ptr<const ControlState>& state) = 0;
};

// Fans accepted control states out to every watching stream.
class StateBroadcaster {
 public:
  void add(StateSink* s) {
    std::lock_guard<std::mutex> lock(mu_);
    sinks_.push_back(s);
  }
  void remove(StateSink* s) {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = sinks_.begin(); it != sinks_.end(); ++it)
      if (*it == s) {
        sinks_.erase(it);
        return;
      }
  }
  void publish(const std::shared_ptr<const ControlState>& state) {
    std::lock_guard<std::mutex> lock(mu_);
    for (StateSink* s : sinks_) s->pushState(state);
  }

 private:
  std::mutex mu_;
  std::vector<StateSink*> sinks_;
};

struct ServiceContext {
  const ServedModel& model;
  MotionController& controller;
  FrameScheduler& scheduler;
  StateBroadcaster& states;
  Logger log;
};

}  // namespace mhg::server
