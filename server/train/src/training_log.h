#pragma once
// A stage's training record in its folder: log.csv (loss, PSNR, Gaussians and time every few
// iterations), val.csv (the score at each checkpoint) and curve.png drawn from both.
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace mhg::train {

class TrainingLog {
 public:
  explicit TrainingLog(std::filesystem::path folder) : folder_(std::move(folder)) {}

  // Fresh files with their headers.
  void start();
  // Goes on from a checkpoint at `iteration`: both files are cut back to it (a run stopped
  // after its last checkpoint must not leave iterations the resumed run does again) and the
  // curves so far are read from them.
  void resumeAt(int iteration);

  void record(int iteration, double loss, double psnr, int64_t gaussians, double seconds);
  void recordVal(int iteration, double psnr, double ssim);
  // curve.png: val and train PSNR, and the loss.
  void plot(const std::string& title) const;
  double lastPsnr() const { return lastPsnr_; }
  double lastLoss() const { return curveLoss_.empty() ? 0.0 : curveLoss_.back().second; }

 private:
  std::filesystem::path folder_;
  std::ofstream log_;
  double lastPsnr_ = 0;
  std::vector<std::pair<double, double>> curveLoss_, curvePsnr_, curveVal_;
};

}  // namespace mhg::train
