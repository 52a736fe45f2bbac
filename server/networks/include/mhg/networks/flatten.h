#pragma once
// Flattening the node networks to the motion the server serves. Serving evaluates each node's
// network once, at its anchor, and moves the node rigidly; per-Gaussian composition (the
// paper's) evaluates it at every Gaussian the node moves. Decomposition trains the served
// motion, so a network is free to vary over its node where serving never asks it, and the two
// drift apart (learned arm: 0.39 dB of PSNR). Flattening makes every network read time alone: the
// weights on the encoded point are folded into the first layer's bias at the anchor and set to
// zero, and the networks are then fitted, from there, to their own served outputs over time (a
// dependent node's anchor moves with its parent, so its input changes with time). Afterwards
// per-Gaussian composition equals the served motion and the served motion is what it was, up
// to the fit. No LibTorch in this header.
#include <vector>

#include "mhg/cli/logger.h"
#include "mhg/hierarchy/motion_tree.h"
#include "mhg/hierarchy/node_network.h"

namespace mhg::networks {

struct FlattenOptions {
  int steps = 2000;
  int times = 256;      // node times in [0, 1] fitted at, evenly spaced
  double rate = 1e-3;   // Adam's rate, decaying to a hundredth over the steps
  double extent = 1.0;  // scene size: the report's positions are in its units
};

// Means over the report's points and times.
struct FlattenReport {
  double gapBefore = 0, gapAfter = 0;  // |per-Gaussian - per-node| position
  double gapRotationBeforeDeg = 0, gapRotationAfterDeg = 0;
  double servedShift = 0;  // |per-node after - per-node before| position
  double seconds = 0;
  int steps = 0;
};

// Fills `report` when given, measured at `points` (canonical centres, `nodeOf` their nodes).
NetworkBank flattenNetworks(const MotionTree& tree, const NetworkBank& bank, const FlattenOptions& options,
                            const Logger& log, FlattenReport* report, const std::vector<Vec3>& points = {},
                            const std::vector<int>& nodeOf = {});

}  // namespace mhg::networks
