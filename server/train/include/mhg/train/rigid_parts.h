#pragma once
// Rigid parts from a deformation source, without masks: every Gaussian's own rigid motion
// over time is a feature that all Gaussians of one rigid part share, so density clustering of
// it finds the parts whatever their shape. At each sampled time t_k, with R_i(t) the
// Gaussian's rotation from canonical (r_i(t) r_i^-1) and x_i its canonical centre:
//   rotation     w_i(t_k) = log R_i(t_k)                      (radians)
//   translation  u_i(t_k) = (x_i(t_k) - R_i(t_k) x_i) / T     (T: the translation range)
// so a part turning about a joint and one sliding both stand apart from their neighbours,
// while points along one link (which a displacement feature would spread from zero at the
// joint to the most at the tip) coincide. No LibTorch in this header.
#include <cstddef>
#include <vector>

#include "mhg/cluster/hdbscan.h"
#include "mhg/train/deformation_source.h"

namespace mhg::train {

struct RigidPartOptions {
  int times = 64;             // K: times sampled uniformly over [0, 1]
  // R_i(t) and the translation from the rigid motion of the Gaussian's this many nearest
  // neighbours (canonical space; Kabsch on positions), or with 0 from the source's own
  // rotation of the Gaussian, which photometric training barely constrains.
  int neighbours = 0;
  int components = 8;         // principal components the clustering sees
  size_t pcaSample = 5000;    // rows the principal axes are estimated from
  // A thousandth of a radian or of T apart is one rigid motion (float noise on a part that
  // stands still is no structure). The whole set is never one cluster: its best split is
  // kept, and parts that do not move against each other are joined again afterwards (init's
  // removal rule). A learned deformation's features form one continuum at the top of the
  // condensed tree (the 200x200 arm: one node, mIoU 0.04; split, 6 nodes, 0.29).
  cluster::HdbscanOptions clustering{.minClusterSize = 30, .allowSingleCluster = false, .minDistance = 1e-3f};
};

struct RigidParts {
  std::vector<int> labels;  // per Gaussian: its part, or -1 (noise: no part claims it)
  int parts = 0;
  double translationRange = 0;  // T as the source's samples give it
  double explained = 0;         // share of the features' variance the components keep
};

// Features as above: n rows of 6K floats, [w(t_0), u(t_0), w(t_1), ...].
std::vector<float> rigidMotionFeatures(const DeformationSource& source, int times, int neighbours,
                                       double translationRange);

RigidParts findRigidParts(const DeformationSource& source, const RigidPartOptions& options);

}  // namespace mhg::train
