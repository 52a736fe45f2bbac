#pragma once
// Training profiles of the reconstruction (the deformable-Gaussian stage and the hierarchy's). `paper` follows DGS (for
// a GPU); `fast` is the same method sized for a 2-core CPU: fewer Gaussians, a smaller network, fewer iterations.
#include <string>
#include <vector>

#include "mhg/hierarchy/node_network.h"
#include "mhg/splat/rasterizer.h"
#include "mhg/train/deform_model.h"

namespace mhg::train {

// A rate decaying exponentially from `a` at t = 0 to `b` at t = 1, as the profiles' schedules do.
double logLerp(double a, double b, double t);

struct TrainProfile {
  std::string name;
  int iterations = 40000;
  // The run lasts at least this many passes over the training views: a dataset with more views
  // gets iterations = min_passes x views (the phases below stay where they are). 0: off.
  double minPasses = 0;
  int warmup = 3000;  // iterations without deformation (static Gaussians)
  int densifyFrom = 500, densifyUntil = 15000, densifyInterval = 100;
  int opacityResetInterval = 3000;
  double gradThreshold = 0.0002;  // screen-space gradient (NDC) that triggers clone/split
  double percentDense = 0.01;     // of the scene extent: below it clone, above it split
  double pruneOpacity = 0.005;
  int64_t initialGaussians = 100000;
  int64_t maxGaussians = 1000000;
  int shDegree = 3;
  int shIncreaseInterval = 1000;  // one more SH band every this many iterations
  double ssimWeight = 0.2;
  // Share of iterations rendered over a random colour, their targets recomposited over it
  // (background pixels take the colour; the silhouette band, whose coverage the images do not
  // keep, takes the render itself, so it adds no loss): Gaussians that hide against the
  // dataset's background stop being free. 0 turns it off.
  double randomBackground = 0;
  // Weight of the Gaussians' mean opacity in the loss while densification runs: a Gaussian that
  // no training view needs (hidden behind the object, or dark against the dark background)
  // fades and is pruned instead of floating where a new camera sees it; after the window it
  // would only bias the opacities that stay. 0 turns it off.
  double opacityReg = 0;
  // Weight of the deformation's jerk in time (timeJerk, deform_model.h) at time_smoothness_points
  // random Gaussians a step, one training view's spacing apart: a part may move as fast as the
  // views show but not jump between two of them. 0 turns it off.
  double timeSmoothness = 0;
  int timeSmoothnessPoints = 1024;
  double lowPass = 0.3;  // px^2 added to projected covariances, in training and scoring (INRIA's)
  // Learning rates (positions scaled by the scene extent, decaying exponentially to *Final).
  double lrPosition = 1.6e-4, lrPositionFinal = 1.6e-6;
  double lrFeature = 2.5e-3, lrOpacity = 0.05, lrScale = 5e-3, lrRotation = 1e-3;
  double lrDeform = 8e-4, lrDeformFinal = 1.6e-6;
  DeformNetConfig network;
  int checkpointInterval = 5000;

  // The hierarchy's initialisation (paper Sec. 3.2; hierarchy_init.h).
  int initTimes = 32;         // times sampled: max(init_times, training views), as K_0 = max(2^5, n)
  int useMasks = 1;           // parts from DATA/masks (finest level) where the dataset has them
  int minClusterSize = 30;    // HDBSCAN's smallest part, in Gaussians
  int motionNeighbours = 0;   // rigid motion per Gaussian from this many neighbours (0: its own rotation)
  int motionSplitWhole = 1;   // parts from motion: the clustering keeps its best split, never the whole set
  double ucCost = 0.05;       // joint residual (T units) above which an edge is uc
  double ucCarried = 0.5;     // a uc part hangs from the part leaving at most this share of the root's relative motion
  double ncResidual = 0.002;  // a part's own non-rigidity (T units) above which its edge is nc
  double ncCost = 0.002;      // joint residual (T units) above which a constrained edge is nc
  // A part turning against its parent by less than remove_rotation x 2 pi (RMS) with its joint
  // within remove_joint (T units) joins it (the paper's removal at 2% of the ranges).
  double removeRotation = 0.02, removeJoint = 0.02;
  // The node networks (paper Sec. 3.3: DGS's deformation network, 8 x 256) and how long they are
  // distilled from the initial parts' motion.
  NetworkConfig nodeNetwork;
  int distillSteps = 2000;
  int distillPoints = 32;  // Gaussians per node the networks are distilled at (beside the anchor)

  // The decomposition (paper Sec. 3.3, hierarchy_decompose.h): the node networks and the
  // Gaussians trained on the images under the hierarchy, L_c + alpha L_S + beta L_T + gamma L_H.
  int decomposeIterations = 30000;
  double alphaSpatial = 0.05;  // alpha for rc and nc nodes (0 for uc and the root)
  double betaTemporal = 0.1, gammaOrthogonal = 0.1;
  // The node networks' rate, decaying exponentially: they start distilled, so a fine-tuning
  // rate (8e-4 as DGS trains from scratch shakes them: robot arm test 35.8 dB against 38.9).
  double lrNode = 1e-4, lrNodeFinal = 1e-6;
  int regPoints = 128;  // Gaussians per node the regularisers evaluate each iteration
  // Ours, not the paper's: weight of the gap between the per-Gaussian and the per-node motion of
  // the regularisers' sample (squared distance / scale^2 + 1 - (q . q')^2), what serving
  // fidelity measures. 0 turns it off.
  double fidelity = 0;
  // Ours, not the paper's: at the end of decompose and refine, the node networks flattened to
  // read time alone (mhg/networks/flatten.h), fitted for flatten_steps to the served motion, so
  // per-Gaussian composition equals what is served (learned arm: 0.39 dB apart before, 0.000 after;
  // docs/BENCHMARKS.md); 0 turns it off. The stage's report measures the gap at flatten_points
  // of each node's Gaussians.
  int flattenSteps = 2000;
  int flattenPoints = 64;
  // With masks (ours): the weight of the mask term, three nodes rendered one per colour channel
  // against their mask parts (L1), in decomposition and refinement's training (learned arm
  // mIoU after refine 0.727 without, 0.745 at 0.1, 0.766 at 0.5; docs/BENCHMARKS.md). 0 turns
  // it off.
  double maskWeight = 0.5;
  int decomposeGaussians = 1;  // 1: the Gaussians train beside the networks; 0: they stay as init left them

  // The refinement (paper Sec. 3.4, refinement.h): rounds of reassign, merge, remove, split and
  // edges, each followed by refine_iterations of decomposition; the thresholds as refinement.h
  // defines them (the paper's 10%, 2%, 150%, 100%, top 10%, every 5k of 20k).
  int refineRounds = 4;
  int refineIterations = 20000;
  double refineMerge = 0.10, refineRemove = 0.02, refineSplit = 1.5, refineReassign = 1.0;
  double refineOutliers = 0.10;
  double refineFloor = 0.01;  // T units: the source's noise
  int refinePasses = 4;
  // With masks, each round first moves a Gaussian to the node whose mask part holds more than
  // this share of its weight in the masked pixels under the served motion
  // (mask_reassignment.h); 1 turns it off.
  double refineMaskShare = 0.5;

  // Sets one field by its name (as `--set` spells it: warmup, lr_deform, network_width, ...).
  // Throws std::invalid_argument naming the problem for an unknown name or a bad value.
  void set(const std::string& field, const std::string& value);
  // Throws std::invalid_argument naming the first field out of its range.
  void validate() const;
  // The iteration count for a dataset of `views` training views (see minPasses).
  int iterationsFor(size_t views) const;
  // This profile over exactly `n` iterations (minPasses off), its phases scaled to keep the
  // schedule's shape: what `mhg-train --iterations` runs.
  TrainProfile scaledTo(int n) const;
  // The field names set() takes, each with its current value ("name=value"), in order.
  std::vector<std::string> fields() const;

  static TrainProfile paper();
  static TrainProfile fast();
  // Throws std::invalid_argument for an unknown name.
  static TrainProfile named(const std::string& name);
};

}  // namespace mhg::train
