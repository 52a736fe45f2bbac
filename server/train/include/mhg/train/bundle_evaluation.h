#pragma once
// Includes LibTorch. Scoring a model bundle (what mhg-server serves) on a dataset split: its
// Gaussians moved by the hierarchy, in one of two modes,
//   per-node      every Gaussian by its node's global transform, the node networks evaluated
//                 at the node's anchor: what the server streams and clients render;
//   per-Gaussian  every node network in a Gaussian's chain evaluated at that Gaussian: the
//                 paper's composition;
// then PSNR/SSIM as for any model, and the parts: the node drawn at each pixel (the largest
// contribution) against the true parts' masks, one-to-one Hungarian matching, mean IoU.
#include <functional>
#include <memory>

#include "mhg/cluster/matching.h"
#include "mhg/networks/hierarchy_motion.h"
#include "mhg/networks/model.h"
#include "mhg/train/deformation_source.h"
#include "mhg/train/evaluation.h"

namespace mhg::train {

class BundlePoser {
 public:
  BundlePoser(const networks::Model& model, networks::MotionMode mode);
  // The bundle's Gaussians at scene time t (default controls, the clip played once: t = 1 is
  // its last pose), node ids kept.
  GaussianCloud at(double t) const;
  const networks::Model& model() const { return model_; }

 private:
  networks::Model model_;
  networks::MotionMode mode_;
  std::shared_ptr<const MotionTree> tree_;
  mutable networks::NetworkStack stack_{nullptr};
  torch::Tensor nodeOf_, canonical_;
};

struct PartScore {
  int level = 0;  // the mask level scored (the finest)
  cluster::PartMatch match;
};

struct BundleRenderOptions {
  Vec3f background = Vec3f::Zero();
  float lowPass = splat::kLowPass;
};

SplitScore evaluateBundle(const BundlePoser& poser, const dataset::Split& split, const BundleRenderOptions& options,
                          const std::function<void(size_t, const torch::Tensor&)>& onView = {});

// `split` must hold masks (the true parts, e.g. read with maskRoot DATA/gt/parts); the finest
// level is scored over the pixels either labels as a part. Throws std::invalid_argument when
// it has none.
PartScore scoreBundleParts(const BundlePoser& poser, const dataset::Split& split, const BundleRenderOptions& options);

// The parts a deformation source leaves within reach: every Gaussian takes the true part it
// draws most (the largest contribution, as scored) over `train`'s views, and those labels are
// scored on `split` as the source moves them. Labels alone, on these Gaussians and this
// motion, do no better; a hierarchy can only by retraining them. Both splits must hold the
// true parts' masks (as scoreBundleParts); a Gaussian that draws no part's pixel goes to the
// background's side of the score (no part).
PartScore partsCeiling(const DeformationSource& source, const dataset::Split& train, const dataset::Split& split,
                       const BundleRenderOptions& options);

}  // namespace mhg::train
