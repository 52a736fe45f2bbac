#pragma once
// Trains deformable Gaussians on a D-NeRF dataset: random initialisation in the scene bounds,
// static warm-up, then the deformation network; L1 + D-SSIM; Adam with per-parameter rates
// and decay; densification (clone and split by screen-space gradient), pruning and opacity
// resets. Progress on stderr, checkpoints (resumable, and a resumed run continues as the
// uninterrupted one would), previews and training curves in the output folder.
#include <functional>
#include <string>

#include "mhg/dataset/dnerf.h"
#include "mhg/train/deform_model.h"
#include "mhg/train/profile.h"

namespace mhg::train {

struct TrainOptions {
  std::string data;
  std::string out;  // the stage writes into out/deform
  TrainProfile profile = TrainProfile::fast();
  bool resume = false;
  bool overwrite = false;  // start over in a folder that holds a model (else refused)
  Vec3f background = Vec3f::Zero();
  int downscale = 1;
  int threads = 0;  // 0: every core
  uint64_t seed = 1;
  Vec3 boundsMin = Vec3::Constant(-1.3), boundsMax = Vec3::Constant(1.3);  // initial points (D-NeRF's cube)
  bool progress = true;
  // Asked before the first iteration and after each one; true ends the run, with a checkpoint
  // of the iteration just done (mhg-train asks whether Ctrl-C was pressed).
  std::function<bool(int iteration)> shouldStop;
};

struct TrainResult {
  int iterations = 0;
  int64_t gaussians = 0;
  double seconds = 0;
  double trainPsnr = 0;  // running mean over the last iterations
  double valPsnr = 0, valSsim = 0;
  std::string folder;  // out/deform
  bool interrupted = false;  // stopped by shouldStop before the profile's last iteration
};

// A trained (or checkpointed) deformable model as saved in out/deform.
struct DeformModel {
  CanonicalGaussians gaussians;
  DeformNet net{nullptr};
  TrainProfile profile;
  int iteration = 0;
  std::string data;                  // the dataset it was trained on (absolute path)
  Vec3f background = Vec3f::Zero();  // and the dataset options it was trained with
  int downscale = 1;
  // Gaussians at time t (the network on once past the warm-up).
  GaussianTensors at(double t) const;
  // The same as a cloud (PLY parameters: log scales, unit quaternions, opacity logits), the SH
  // bands the model has not switched on yet zero.
  GaussianCloud cloudAt(double t) const;
};

TrainResult trainDeform(const TrainOptions& options);
// Loads out/deform (or a folder that is one). Throws FormatError naming the problem.
DeformModel loadDeformModel(const std::string& dir);

// Mean PSNR and SSIM of the model on a split, with each render handed to `onView` when set.
struct SplitScore {
  double psnr = 0, ssim = 0;
  std::vector<double> viewPsnr, viewSsim;
};
SplitScore evaluate(const DeformModel& model, const dataset::Split& split, const Vec3f& background,
                    const std::function<void(size_t, const torch::Tensor&)>& onView = {});

}  // namespace mhg::train
