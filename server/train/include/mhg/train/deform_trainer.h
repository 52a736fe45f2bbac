#pragma once
// Trains deformable Gaussians on a D-NeRF dataset: random initialisation in the scene bounds,
// static warm-up, then the deformation network; L1 + D-SSIM; Adam with per-parameter rates
// and decay; densification (clone and split by screen-space gradient), pruning and opacity
// resets. Progress on stderr, checkpoints (resumable, and a resumed run continues as the
// uninterrupted one would), previews and training curves in the output folder.
#include <functional>
#include <string>

#include "mhg/dataset/dnerf.h"
#include "mhg/train/deform_checkpoint.h"
#include "mhg/train/evaluation.h"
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
  int planned = 0;  // the run's length: the profile's iterations, or min_passes over the views
  int64_t gaussians = 0;
  double seconds = 0;
  double trainPsnr = 0;  // running mean over the last iterations
  double valPsnr = 0, valSsim = 0;
  std::string folder;  // out/deform
  bool interrupted = false;  // stopped by shouldStop before the profile's last iteration
};

TrainResult trainDeform(const TrainOptions& options);

// The scene size position learning rates are scaled by: 1.1 x the largest distance of a camera
// from the cameras' centroid, as 3DGS measures scenes.
double cameraExtent(const dataset::Split& split);
}  // namespace mhg::train
