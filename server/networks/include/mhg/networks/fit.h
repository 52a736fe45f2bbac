#pragma once
// Fits node networks to a known local motion (a built-in scene's analytic motion): the
// targets are the local motion along the learned chain, rotations as an unwrapped axis-angle
// vector so spinning parts stay smooth. No LibTorch in this header.
#include <memory>
#include <vector>

#include "mhg/cli/logger.h"
#include "mhg/hierarchy/motion_model.h"
#include "mhg/hierarchy/motion_tree.h"
#include "mhg/hierarchy/node_network.h"

namespace mhg::networks {

struct FitOptions {
  NetworkConfig network;
  InputNormalization normalization;
  int steps = 1500;
  int times = 64;  // node times sampled in [0, 1]
  unsigned seed = 1;
  double extent = 1.0;  // scene size, for the relative position error
  // Per node, canonical points (its Gaussians) the networks are fitted at beside its anchor, so
  // they hold over the node and not only where serving evaluates them: what per-Gaussian
  // composition needs. Empty: the anchors alone.
  std::vector<std::vector<Vec3>> samples;
};

// How well the fitted networks reproduce the target motion (over the whole chain).
struct FitReport {
  double maxRotationErrorDeg = 0.0;  // per node, local rotation
  double meanRotationErrorDeg = 0.0;
  double maxPositionError = 0.0;  // anchor's global position, relative to the scene extent
  double meanPositionError = 0.0;
  double seconds = 0.0;
  int steps = 0;
};

// Returns the fitted bank; fills `report` (when given) with its error against `target`.
NetworkBank fitNetworks(const MotionTree& tree, std::shared_ptr<const LocalMotionModel> target,
                        const FitOptions& options, const Logger& log, FitReport* report);


}  // namespace mhg::networks
