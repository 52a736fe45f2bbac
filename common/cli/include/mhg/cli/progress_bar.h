#pragma once
// The progress line of the command-line tools. On a terminal it is redrawn in place at most
// ten times a second; on a pipe or a file it prints a line every 5%, so logs stay readable.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace mhg::cli {

class ProgressBar {
 public:
  enum class Mode { Auto, Terminal, Lines };  // Auto: Terminal when `out` is a terminal

  // Counts `unit`s ("it", "views") up to `total`; a resumed count starts at `first`, and the
  // rate is measured from there.
  ProgressBar(std::string label, int64_t total, std::string unit, int64_t first = 0, std::FILE* out = stderr,
              Mode mode = Mode::Auto);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // `done` of the total with `detail` ("loss 0.01  PSNR 30 dB") after the count; whether a
  // call prints depends on the mode, the total is always shown once.
  void update(int64_t done, const std::string& detail = "");
  // A line of its own (a checkpoint's report) that the bar does not overwrite.
  void note(const std::string& line);
  // Ends the bar's line; the destructor does it too.
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_, unit_;
  int64_t total_, first_;
  std::FILE* out_;
  bool terminal_;
  Clock::time_point start_, lastShown_;
  int64_t lastBucket_ = -1;
  bool drawn_ = false, shownTotal_ = false;
};

}  // namespace mhg::cli
