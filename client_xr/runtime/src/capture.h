#pragma once
// Saves submitted eye images: MHG_XR_CAPTURE_DIR/frame%06d_view%d.png, RGB, the bytes as the
// swapchain stores them. xrEndFrame only reads the images back; the PNGs are encoded and
// written on the writer's own thread, so a frame waits for the encoding only when more than
// kQueued images are still waiting. Every queued image is written before the writer goes.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace mhg::xr {

std::string capturePath(const std::string& dir, uint64_t frame, uint32_t view);

class CaptureWriter {
 public:
  static constexpr size_t kQueued = 4;

  CaptureWriter();
  ~CaptureWriter();  // writes what is queued
  CaptureWriter(const CaptureWriter&) = delete;
  CaptureWriter& operator=(const CaptureWriter&) = delete;

  void write(std::string path, uint32_t width, uint32_t height, std::vector<uint8_t> rgb);
  // Writes what is queued and stops the thread (nothing may be written after).
  void finish();
  // Images written so far (failures are logged with their file).
  uint64_t written() const;

 private:
  struct Job {
    std::string path;
    uint32_t width, height;
    std::vector<uint8_t> rgb;
  };
  void run();

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Job> jobs_;
  bool stopping_ = false;
  uint64_t written_ = 0;
  std::thread thread_;  // last: started once the rest exists
};

}  // namespace mhg::xr
