#include "mhg/cli/progress_bar.h"

#include <unistd.h>

#include <algorithm>

namespace mhg::cli {

ProgressBar::ProgressBar(std::string label, int64_t total, std::string unit, int64_t first, std::FILE* out, Mode mode)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(std::max<int64_t>(1, total)),
      first_(first),
      out_(out),
      terminal_(mode == Mode::Terminal || (mode == Mode::Auto && isatty(fileno(out)))),
      start_(Clock::now()) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(int64_t done, const std::string& detail) {
  done = std::clamp<int64_t>(done, 0, total_);
  const bool last = done == total_;
  if (last && shownTotal_) return;
  const Clock::time_point now = Clock::now();
  if (terminal_) {
    if (!last && drawn_ && now - lastShown_ < std::chrono::milliseconds(100)) return;
  } else {
    const int64_t bucket = done / std::max<int64_t>(1, total_ / 20);
    if (!last && bucket == lastBucket_) return;
    lastBucket_ = bucket;
  }
  lastShown_ = now;
  shownTotal_ = last;

  const int width = 28;
  std::string bar(static_cast<size_t>(width * done / total_), '#');
  bar.resize(width, '.');
  const double seconds = std::chrono::duration<double>(now - start_).count();
  const double rate = (done - first_) / std::max(seconds, 1e-6);
  char eta[32] = "ETA --";
  if (done > first_) {
    const int left = static_cast<int>((total_ - done) / rate);
    std::snprintf(eta, sizeof eta, "ETA %dm%02ds", left / 60, left % 60);
  }
  std::fprintf(out_, "%s%s%s[%s] %lld/%lld%s%s  %.1f %s/s  %s%s", terminal_ ? "\r" : "", label_.c_str(),
               label_.empty() ? "" : " ", bar.c_str(), static_cast<long long>(done), static_cast<long long>(total_),
               detail.empty() ? "" : "  ", detail.c_str(), done > first_ ? rate : 0.0, unit_.c_str(), eta,
               terminal_ ? "\033[K" : "\n");
  std::fflush(out_);
  drawn_ = terminal_;
}

void ProgressBar::note(const std::string& line) {
  std::fprintf(out_, "%s%s\n", drawn_ ? "\r\033[K" : "", line.c_str());
  std::fflush(out_);
  drawn_ = false;
}

void ProgressBar::finish() {
  if (!drawn_) return;
  std::fputc('\n', out_);
  std::fflush(out_);
  drawn_ = false;
}

}  // namespace mhg::cli
