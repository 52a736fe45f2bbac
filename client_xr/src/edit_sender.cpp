#include "edit_sender.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "mhg/control/command_text.h"

namespace mhg::xr {

EditSender::EditSender(net::ClientSession& session) : session_(session), worker_([this] { run(); }) {}

EditSender::~EditSender() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    queue_.clear();
  }
  wake_.notify_all();
  worker_.join();
}

void EditSender::post(const Edit& edit, const SceneLimits& limits) {
  const std::string problem = validate(edit.command, &limits);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!problem.empty()) {
    if (problem != error_) spdlog::warn("edit not sent: {}: {}", commandText(edit.command), problem);
    error_ = problem;
    return;
  }
  if (!edit.key.empty())
    for (Edit& queued : queue_)
      if (queued.key == edit.key) {
        queued = edit;
        return;
      }
  queue_.push_back(edit);
  wake_.notify_all();
}

std::string EditSender::lastError() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

uint64_t EditSender::sent() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sent_;
}

bool EditSender::drain(double seconds) {
  std::unique_lock<std::mutex> lock(mutex_);
  return wake_.wait_for(lock, std::chrono::microseconds(static_cast<int64_t>(seconds * 1e6)),
                        [&] { return queue_.empty() && !busy_; });
}

void EditSender::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (stopping_) return;
    const Edit edit = queue_.front();
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    const CommandResult r = session_.send(edit.command);
    // Continuous edits (a drag) would flood the log; discrete ones say what they did.
    if (edit.key.empty() || !r.ok) {
      if (r.ok) spdlog::info("{} -> version {}", commandText(edit.command), r.version);
      else spdlog::warn("{} refused: {}", commandText(edit.command), r.error);
    }
    lock.lock();
    busy_ = false;
    sent_++;
    error_ = r.ok ? std::string() : r.error;
    wake_.notify_all();
  }
}

}  // namespace mhg::xr
