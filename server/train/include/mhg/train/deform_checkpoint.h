#pragma once
// The folder of a deform stage (out/deform): the model (model.json, gaussians.pt, deform.pt,
// gaussians.ply), which mhg-eval and later stages read, and the rest of training's state
// (both optimisers, the trainer's statistics and random streams), which --resume reads. One
// checkpoint is staged and renamed into place whole (staged_files.h).
#include <torch/torch.h>

#include <string>
#include <vector>

#include "mhg/scene/gaussian_cloud.h"
#include "mhg/train/gaussian_adam.h"
#include "mhg/train/profile.h"

namespace mhg::train {

// A trained (or checkpointed) deformable model.
struct DeformModel {
  CanonicalGaussians gaussians;
  DeformNet net{nullptr};
  TrainProfile profile;
  int iteration = 0;
  std::string data;                  // the dataset it was trained on (absolute path)
  Vec3f background = Vec3f::Zero();  // and the dataset options it was trained with
  int downscale = 1;
  // Where a model that was not trained here came from (dgs_import.h); empty for ours.
  std::string imported;
  // Gaussians at time t (the network on once past the warm-up).
  GaussianTensors at(double t) const;
  // The same as a cloud (PLY parameters: log scales, unit quaternions, opacity logits), the SH
  // bands the model has not switched on yet zero.
  GaussianCloud cloudAt(double t) const;
};

// SH bands switched on at an iteration (one more every shIncreaseInterval).
int activeDegree(const TrainProfile& p, int iteration);

// Loads out/deform (or a folder that is one). Throws FormatError naming the problem.
DeformModel loadDeformModel(const std::string& dir);

// What a checkpoint holds beside the model.
struct CheckpointState {
  double seconds = 0;  // of training so far
  double extent = 1;   // the scene size training measured
  double valPsnr = 0, valSsim = 0;
  std::vector<torch::Tensor> gaussianOptimizer;  // GaussianAdam::state()
  torch::optim::Adam* networkOptimizer = nullptr;
  std::vector<torch::Tensor> trainer;  // the trainer's own state (statistics, random streams)
};

// Writes `model` and `state` into `folder` as one checkpoint.
void saveCheckpoint(const std::string& folder, const DeformModel& model, const CheckpointState& state);

// Writes a model that has no training state of ours (an import) into `folder`: it can be
// read, scored and built on, not resumed.
void saveImportedModel(const std::string& folder, const DeformModel& model);

// The training state of the checkpoint in `folder`: fills both optimisers (attached to the
// loaded model) and returns the seconds so far and the trainer's state (empty when the
// checkpoint predates it). Throws FormatError naming the file.
struct ResumedState {
  double seconds = 0;
  std::vector<torch::Tensor> trainer;
};
ResumedState loadCheckpointState(const std::string& folder, GaussianAdam& gaussianOptimizer,
                                 torch::optim::Adam& networkOptimizer);

}  // namespace mhg::train
