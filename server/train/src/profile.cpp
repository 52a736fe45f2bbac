#include "mhg/train/profile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <variant>

namespace mhg::train {
namespace {

using FieldRef = std::variant<int*, int64_t*, double*>;

// Every tunable field by its --set name.
std::vector<std::pair<const char*, FieldRef>> table(TrainProfile& p) {
  return {{"iterations", &p.iterations},
          {"min_passes", &p.minPasses},
          {"warmup", &p.warmup},
          {"densify_from", &p.densifyFrom},
          {"densify_until", &p.densifyUntil},
          {"densify_interval", &p.densifyInterval},
          {"opacity_reset_interval", &p.opacityResetInterval},
          {"grad_threshold", &p.gradThreshold},
          {"percent_dense", &p.percentDense},
          {"prune_opacity", &p.pruneOpacity},
          {"initial_gaussians", &p.initialGaussians},
          {"max_gaussians", &p.maxGaussians},
          {"sh_degree", &p.shDegree},
          {"sh_increase_interval", &p.shIncreaseInterval},
          {"ssim_weight", &p.ssimWeight},
          {"random_background", &p.randomBackground},
          {"opacity_reg", &p.opacityReg},
          {"time_smoothness", &p.timeSmoothness},
          {"time_smoothness_points", &p.timeSmoothnessPoints},
          {"low_pass", &p.lowPass},
          {"lr_position", &p.lrPosition},
          {"lr_position_final", &p.lrPositionFinal},
          {"lr_feature", &p.lrFeature},
          {"lr_opacity", &p.lrOpacity},
          {"lr_scale", &p.lrScale},
          {"lr_rotation", &p.lrRotation},
          {"lr_deform", &p.lrDeform},
          {"lr_deform_final", &p.lrDeformFinal},
          {"network_layers", &p.network.layers},
          {"network_width", &p.network.width},
          {"position_bands", &p.network.positionBands},
          {"time_bands", &p.network.timeBands},
          {"checkpoint_interval", &p.checkpointInterval},
          {"init_times", &p.initTimes},
          {"use_masks", &p.useMasks},
          {"min_cluster_size", &p.minClusterSize},
          {"motion_neighbours", &p.motionNeighbours},
          {"motion_split_whole", &p.motionSplitWhole},
          {"uc_cost", &p.ucCost},
          {"uc_carried", &p.ucCarried},
          {"nc_residual", &p.ncResidual},
          {"nc_cost", &p.ncCost},
          {"remove_rotation", &p.removeRotation},
          {"remove_joint", &p.removeJoint},
          {"node_layers", &p.nodeNetwork.hiddenLayers},
          {"node_width", &p.nodeNetwork.width},
          {"node_position_bands", &p.nodeNetwork.positionBands},
          {"node_time_bands", &p.nodeNetwork.timeBands},
          {"distill_steps", &p.distillSteps},
          {"distill_points", &p.distillPoints},
          {"decompose_iterations", &p.decomposeIterations},
          {"alpha", &p.alphaSpatial},
          {"beta", &p.betaTemporal},
          {"gamma", &p.gammaOrthogonal},
          {"lr_node", &p.lrNode},
          {"lr_node_final", &p.lrNodeFinal},
          {"reg_points", &p.regPoints},
          {"fidelity", &p.fidelity},
          {"flatten_steps", &p.flattenSteps},
          {"flatten_points", &p.flattenPoints},
          {"mask_weight", &p.maskWeight},
          {"decompose_gaussians", &p.decomposeGaussians},
          {"refine_rounds", &p.refineRounds},
          {"refine_iterations", &p.refineIterations},
          {"refine_merge", &p.refineMerge},
          {"refine_remove", &p.refineRemove},
          {"refine_split", &p.refineSplit},
          {"refine_reassign", &p.refineReassign},
          {"refine_outliers", &p.refineOutliers},
          {"refine_floor", &p.refineFloor},
          {"refine_passes", &p.refinePasses},
          {"refine_mask_share", &p.refineMaskShare}};
}

}  // namespace

void TrainProfile::set(const std::string& field, const std::string& value) {
  for (auto& [name, ref] : table(*this)) {
    if (field != name) continue;
    size_t used = 0;
    try {
      if (auto* d = std::get_if<double*>(&ref)) {
        const double v = std::stod(value, &used);
        if (used == value.size() && v >= 0) return void(**d = v);
      } else {
        const long long v = std::stoll(value, &used);
        if (used == value.size() && v >= 0) {
          if (auto* i = std::get_if<int*>(&ref)) {
            if (v <= 1000000000) return void(**i = static_cast<int>(v));
          } else {
            return void(*std::get<int64_t*>(ref) = v);
          }
        }
      }
    } catch (const std::exception&) {
    }
    throw std::invalid_argument("'" + value + "' is not a valid value for " + field +
                                (std::holds_alternative<double*>(ref) ? " (a number >= 0)" : " (an integer >= 0)"));
  }
  std::string names;
  for (auto& [name, ref] : table(*this)) names += std::string(names.empty() ? "" : ", ") + name;
  throw std::invalid_argument("unknown profile field '" + field + "' (one of " + names + ")");
}

void TrainProfile::validate() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("profile: ") + what);
  };
  require(iterations >= 1, "iterations must be at least 1");
  require(minPasses <= 100000, "min_passes must be at most 100000");
  require(densifyInterval >= 1 && opacityResetInterval >= 1 && shIncreaseInterval >= 1 && checkpointInterval >= 1,
          "intervals must be at least 1");
  require(shDegree <= 3, "sh_degree must be 0 to 3");
  require(initialGaussians >= 1 && maxGaussians >= initialGaussians,
          "initial_gaussians must be at least 1 and at most max_gaussians");
  require(network.layers >= 2 && network.width >= 1, "the network needs at least 2 layers of width at least 1");
  require(ssimWeight <= 1, "ssim_weight must be in [0, 1]");
  require(randomBackground <= 1, "random_background must be in [0, 1]");
  require(opacityReg <= 1, "opacity_reg must be in [0, 1]");
  require(timeSmoothness <= 1000, "time_smoothness must be in [0, 1000]");
  require(timeSmoothnessPoints >= 1, "time_smoothness_points must be at least 1");
  require(lowPass >= 0.01 && lowPass <= 10, "low_pass must be in [0.01, 10] px^2");
  require(initTimes >= 2 && initTimes <= 4096, "init_times must be 2 to 4096");
  require(minClusterSize >= 2, "min_cluster_size must be at least 2");
  require(motionSplitWhole <= 1, "motion_split_whole must be 0 or 1");
  require(useMasks <= 1, "use_masks must be 0 or 1");
  require(ucCarried >= 0 && ucCarried <= 1, "uc_carried must be in [0, 1]");
  require(ucCost > 0 && ncResidual > 0 && ncCost > 0 && ncCost <= ucCost,
          "uc_cost, nc_residual and nc_cost must be > 0, nc_cost <= uc_cost");
  require(decomposeIterations >= 1, "decompose_iterations must be at least 1");
  require(decomposeGaussians <= 1, "decompose_gaussians must be 0 or 1");
  require(regPoints >= 2, "reg_points must be at least 2");
  require(flattenSteps == 0 || flattenPoints >= 1, "flatten_points must be at least 1 when flatten_steps is set");
  require(lrNode > 0 && lrNodeFinal > 0, "lr_node and lr_node_final must be > 0");
  require(refineRounds <= 100, "refine_rounds must be at most 100");
  require(refineSplit >= 1, "refine_split must be at least 1");
  require(refineOutliers <= 1, "refine_outliers must be in [0, 1]");
  require(refineMaskShare <= 1, "refine_mask_share must be in [0, 1]");
  require(maskWeight <= 100, "mask_weight must be in [0, 100]");
  const std::string node = nodeNetwork.validate();
  require(node.empty(), ("node network: " + node).c_str());
}

std::vector<std::string> TrainProfile::fields() const {
  TrainProfile copy = *this;
  std::vector<std::string> out;
  for (auto& [name, ref] : table(copy)) {
    char buf[64];
    if (auto* d = std::get_if<double*>(&ref))
      std::snprintf(buf, sizeof buf, "%g", **d);
    else if (auto* i = std::get_if<int*>(&ref))
      std::snprintf(buf, sizeof buf, "%d", **i);
    else
      std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(*std::get<int64_t*>(ref)));
    out.push_back(std::string(name) + "=" + buf);
  }
  return out;
}

double logLerp(double a, double b, double t) { return std::exp((1 - t) * std::log(a) + t * std::log(b)); }

int TrainProfile::iterationsFor(size_t views) const {
  const double n = std::ceil(minPasses * static_cast<double>(views));
  return n > iterations ? static_cast<int>(std::min(n, 1e9)) : iterations;
}

TrainProfile TrainProfile::scaledTo(int n) const {
  TrainProfile p = *this;
  const double f = static_cast<double>(n) / iterations;
  p.iterations = n;
  p.minPasses = 0;
  // Short runs keep more of the warm-up: the network must start on Gaussians that fit.
  p.warmup = std::max(static_cast<int>(warmup * f), std::min(warmup, n / 3));
  p.densifyFrom = static_cast<int>(densifyFrom * f);
  p.densifyUntil = static_cast<int>(densifyUntil * f);
  p.opacityResetInterval = std::max(1, static_cast<int>(opacityResetInterval * f));
  p.shIncreaseInterval = std::max(1, static_cast<int>(shIncreaseInterval * f));
  p.checkpointInterval = std::max(1, std::min(checkpointInterval, n));
  return p;
}

TrainProfile TrainProfile::paper() {
  TrainProfile p;
  p.name = "paper";
  // The node networks are DGS's deformation network: 8 x 256, 10 position and 6 time bands
  // (without its skip connection, docs/ARCHITECTURE.md). The rest of the defaults are DGS's.
  p.nodeNetwork = {10, 6, 256, 8};
  p.distillSteps = 5000;
  p.distillPoints = 128;
  return p;
}

TrainProfile TrainProfile::fast() {
  TrainProfile p;
  p.name = "fast";
  p.iterations = 8000;
  // At least 120 passes over the training views: Jumping Jacks' 200 views get 24000
  // iterations (test 35.20 dB against 32.57 with 8000), Lego's 50 keep 8000, where its val has
  // long peaked (docs/BENCHMARKS.md).
  p.minPasses = 120;
  // A short warm-up and a higher densification threshold than DGS's generalise better on 50
  // views of 100x100 (Lego val +1.3 and +0.6 dB in 2000-iteration trials, docs/BENCHMARKS.md);
  // with no warm-up at all the network starts on unfit Gaussians and training collapses.
  p.warmup = 200;
  p.gradThreshold = 0.0004;
  // Box-averaged pixels already hold each pixel's coverage, so the low-pass need not model the
  // pixel box (1/12 px^2): 0.02 px^2 places silhouettes best (Lego 100x100 val 30.35 dB against
  // 29.69 at 0.1 and 28.8 at INRIA's 0.3, Lego 200x200 31.01 against 30.44, Jumping Jacks test
  // 35.11 against 35.20; 0.01 falls back to 29.92); the model keeps its low-pass.
  p.lowPass = 0.02;
  p.densifyFrom = 300;
  p.densifyUntil = 5000;
  p.densifyInterval = 100;
  p.opacityResetInterval = 2000;
  p.initialGaussians = 10000;
  p.maxGaussians = 60000;
  // View-independent colour: Lego 100x100 val +0.21 dB (and steadier over the checkpoints),
  // Jumping Jacks test +0.44 dB, Lego 200x200 val -0.33 dB against degree 1, and cheaper
  // (docs/BENCHMARKS.md).
  p.shDegree = 0;
  // DGS's 6 time bands (up to 32 rad per unit time): the end of a kinematic chain moves with
  // the sum of its links' frequencies (the robot arm's fingers: test 28.60 dB against 26.52
  // with 4 bands), Jumping Jacks test 35.52 against 35.11, Lego 200x200 val 30.85 against 31.01
  // (docs/BENCHMARKS.md).
  p.network = {4, 64, 6, 6};
  p.lrDeform = 1e-3;
  p.lrDeformFinal = 1e-5;
  p.checkpointInterval = 2000;
  // Three times the iterations of the first schedule in decompose and in each refine round:
  // the learned arm, same deform stage and init, seeds 1 / 2: served test 28.44 -> 30.25 and
  // 24.42 -> 25.54 dB, mIoU 0.735 -> 0.772 and 0.679 -> 0.717; from images to the bundle in
  // 16-18 of the 30 minutes the pipeline may take (docs/BENCHMARKS.md).
  p.decomposeIterations = 9000;
  // L_H pushes a child's mean rotation away from its parent's; when every node carries
  // Gaussians the images fix each node's motion, so it can only fight them (robot arm, 300
  // iterations: train 27.7 dB against 36.4 without it; docs/BENCHMARKS.md).
  p.gammaOrthogonal = 0;
  p.regPoints = 32;
  p.refineIterations = 3000;
  return p;
}

TrainProfile TrainProfile::named(const std::string& name) {
  if (name == "paper") return paper();
  if (name == "fast") return fast();
  throw std::invalid_argument("unknown profile '" + name + "' (paper or fast)");
}

}  // namespace mhg::train
