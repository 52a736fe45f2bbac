#include "capture.h"

#include <cstdio>

#include "mhg/imaging/png.h"
#include "runtime.h"

namespace mhg::xr {

std::string capturePath(const std::string& dir, uint64_t frame, uint32_t view) {
  char name[64];
  std::snprintf(name, sizeof name, "/frame%06llu_view%u.png", static_cast<unsigned long long>(frame), view);
  return dir + name;
}

CaptureWriter::CaptureWriter() : thread_([this] { run(); }) {}

CaptureWriter::~CaptureWriter() { finish(); }

void CaptureWriter::finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void CaptureWriter::write(std::string path, uint32_t width, uint32_t height, std::vector<uint8_t> rgb) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return jobs_.size() < kQueued; });
  if (stopping_) return;
  jobs_.push_back({std::move(path), width, height, std::move(rgb)});
  changed_.notify_all();
}

uint64_t CaptureWriter::written() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return written_;
}

void CaptureWriter::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
    if (jobs_.empty()) return;  // stopping, and all written
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    changed_.notify_all();
    lock.unlock();
    bool ok = true;
    try {
      writePngBytes(job.path, int(job.width), int(job.height), job.rgb.data());
    } catch (const std::exception& e) {
      logError(std::string("capture: ") + e.what());
      ok = false;
    }
    lock.lock();
    written_ += ok;
  }
}

}  // namespace mhg::xr
