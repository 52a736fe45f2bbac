#include "frame_scheduler.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace mhg::server {
namespace {

std::chrono::steady_clock::time_point toTimePoint(double s) {
  return std::chrono::steady_clock::time_point(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s)));
}

double nextSlot(double now, double period) { return (std::floor(now / period) + 1.0) * period; }

}  // namespace

FrameScheduler::FrameScheduler(const MotionController& controller, std::vector<Vec3> anchors,
                               const wire::delta::Grid& grid)
    : controller_(controller), anchors_(std::move(anchors)), history_(grid), thread_([this] { run(); }) {}

FrameScheduler::~FrameScheduler() { stop(); }

void FrameScheduler::stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
    entries_.clear();
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void FrameScheduler::set(FrameSink* sink, double rateHz) {
  if (rateHz <= 0.0) {
    remove(sink);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stop_) return;
    const double period = 1.0 / rateHz;
    const double now = steadySeconds();
    bool found = false;
    for (Entry& e : entries_)
      if (e.sink == sink) {
        e.period = period;
        e.next = nextSlot(now, period);
        found = true;
      }
    // A new subscriber gets the current frame at once (at 1 Hz it would otherwise wait up to a
    // second for its first), then joins its rate's grid.
    if (!found) entries_.push_back({sink, period, now});
  }
  cv_.notify_all();
}

void FrameScheduler::remove(FrameSink* sink) {
  std::unique_lock<std::mutex> lock(mu_);
  eraseLocked(sink);
  round_.forget(lock, cv_, sink);
}

void FrameScheduler::eraseLocked(FrameSink* sink) {
  for (auto it = entries_.begin(); it != entries_.end(); ++it)
    if (it->sink == sink) {
      entries_.erase(it);
      return;
    }
}

void FrameScheduler::kick() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    kicked_ = true;
  }
  cv_.notify_all();
}

uint64_t FrameScheduler::framesEvaluated() const {
  std::lock_guard<std::mutex> lock(mu_);
  return evaluated_;
}

uint64_t FrameScheduler::roundsSkipped() const {
  std::lock_guard<std::mutex> lock(mu_);
  return skipped_;
}

void FrameScheduler::run() {
  MotionFrame frame;
  std::unique_lock<std::mutex> lock(mu_);
  while (!stop_) {
    if (entries_.empty()) {
      kicked_ = false;
      cv_.wait(lock);
      continue;
    }
    double earliest = entries_.front().next;
    for (const Entry& e : entries_) earliest = std::min(earliest, e.next);
    if (!kicked_ && steadySeconds() < earliest) {
      cv_.wait_until(lock, toTimePoint(earliest));
      continue;  // re-check: entries may have changed while waiting
    }
    // One evaluation serves every stream that is due now (every stream, after a kick).
    // Offers only hand the frame to each stream's latest-wins slot, so a slow client costs
    // nothing here.
    const bool kicked = kicked_;
    kicked_ = false;
    const double now = steadySeconds();
    std::vector<FrameSink*> due;
    for (Entry& e : entries_) {
      const bool onGrid = e.next <= now + 1e-4;
      if (onGrid) e.next = nextSlot(now, e.period);
      if (onGrid || kicked) due.push_back(e.sink);
    }
    round_.begin(std::move(due));
    lock.unlock();
    bool wanted = false;
    round_.pushAll([&](FrameSink* sink) { wanted = wanted || !sink->congested(); });
    if (wanted) {
      controller_.frameNow(&frame);
      RoundFrame shared(frame, ++roundId_, wallMicros(), anchors_, history_);
      round_.pushAll([&](FrameSink* sink) { sink->pushFrame(shared); });
    } else {
      round_.pushAll([&](FrameSink* sink) { sink->skipped(); });
    }
    lock.lock();
    ++(wanted ? evaluated_ : skipped_);
    round_.end(cv_);
  }
}

}  // namespace mhg::server
