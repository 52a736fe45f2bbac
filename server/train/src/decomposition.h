#pragma once
// The decomposition's training loop (paper Sec. 3.3), shared by the decompose stage and the
// refinement's rounds: a hierarchy's node networks and Gaussians trained on the training
// images. Decided where the paper is silent (docs/ARCHITECTURE.md):
// - the photometric loss renders the Gaussians moved by the per-node motion, each node's
//   networks evaluated at its anchor: what the server serves, so what is trained is what
//   people see, and a step costs one network pass per node, not one per Gaussian and node;
// - the regularisers read the networks at a fresh sample of reg_points Gaussians per node each
//   iteration (the per-Gaussian predictions of Eq. 6-8); L_T pulls a node's network towards
//   one motion over its Gaussians, flattenServed (at the stage's end) makes it one;
// - an epoch is one pass over the training views: L_S is added every `views` iterations;
// - the Gaussians keep training (no densification): positions from 10x the deform stage's final
//   rate down to it, the other rates as the deform stage's, so the canonical shapes can take up
//   what the deformation field did non-rigidly inside a part;
// - with masks (ours, mask_weight): each iteration also adds the mask term (mask_term.h) of
//   three nodes drawn at random, so the Gaussians that draw a part's pixels are that part's
//   node's.
// Includes LibTorch: for the stages' sources only.
#include <torch/torch.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <vector>

#include "mhg/dataset/dnerf.h"
#include "mhg/networks/hierarchy_motion.h"
#include "mhg/networks/model.h"
#include "mhg/networks/network_stack.h"
#include "mhg/train/deform_model.h"
#include "mhg/train/deformation_source.h"
#include "mhg/train/evaluation.h"
#include "mhg/train/gaussian_adam.h"
#include "mhg/train/hierarchy_stages.h"
#include "mhg/train/rasterize.h"
#include "training_log.h"

namespace mhg::train {

// The low-pass a bundle's Gaussians were fitted with (its provenance), else the renderer's.
float bundleLowPass(const networks::Model& m);

// The bundle moved per node (as served) scored on the dataset's val split (train where it has
// none); `split` is set to the one scored.
SplitScore scoreServed(const networks::Model& model, const std::string& data, std::string* split);

// The training views and their images as tensors, read once for every round; with `masks`
// (where the dataset has them) the views keep their finest mask level.
struct TrainingImages {
  dataset::Split split;
  std::vector<torch::Tensor> targets;
  double extent = 1;  // cameraExtent
  static TrainingImages read(const std::string& data, bool masks = false);
};

// The bundle's Gaussians moved as served (per node), as a deformation source: what the mask
// votes are asked under once a hierarchy is trained.
std::unique_ptr<DeformationSource> servedMotion(const networks::Model& model);
// Each node's mask part under the served motion (mask_reassignment.h), 0 where none.
std::vector<int> maskIdsOfNodes(const networks::Model& model, const dataset::Split& masks);

// With flatten_steps, the model's networks flattened to its served motion
// (mhg/networks/flatten.h), the gap measured at up to flatten_points of each node's Gaussians;
// returns what it did for the stage's report (null when off).
nlohmann::json flattenServed(networks::Model& model, const HierarchyOptions& o);

class Decomposition {
 public:
  // Trains `model` on `images`; iterations are numbered from `first` of `total` (the rates'
  // schedule runs over `total`), logged to `log` shifted by `logOffset`.
  Decomposition(const HierarchyOptions& o, networks::Model model, const TrainingImages& images, TrainingLog& log,
                int first, int total, int logOffset);

  // Runs to `total` or until shouldStop (asked with the logged iteration); returns the
  // iteration reached. `label` names the progress bar.
  int run(const char* label, double* trainPsnr);

  // The bundle as trained so far.
  networks::Model result() const;

  // Turns on the mask term (mask_weight > 0 and the images were read with masks): each node's
  // mask id, 0 for none.
  void useMasks(const std::vector<int>& maskIdOfNode);

 private:
  torch::Tensor maskTerm(const networks::RigidBatch& served, size_t view);
  void schedule(int it);
  torch::Tensor fidelityGap(const networks::RigidBatch& served, const torch::Tensor& rows, const torch::Tensor& nodeOf,
                            const torch::Tensor& means, double tau, double scale);

  HierarchyOptions o_;
  TrainProfile p_;
  networks::Model model_;
  MotionTree tree_;
  const TrainingImages& images_;
  TrainingLog& log_;
  int it_, total_, logOffset_;
  RasterOptions raster_;
  CanonicalGaussians g_;
  GaussianAdam adam_;
  networks::NetworkStack stack_{nullptr};
  std::unique_ptr<torch::optim::Adam> netAdam_;
  torch::Tensor nodeOf_;
  std::vector<std::vector<int64_t>> members_;
  std::vector<double> alpha_;
  std::mt19937_64 rng_;
  double lastLoss_ = 0;
  std::vector<torch::Tensor> maskNodes_;  // per view (H, W) int64: node id, -1 background, -2 a part no node holds
};

}  // namespace mhg::train
