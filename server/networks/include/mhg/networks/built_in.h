#pragma once
// A built-in scene (common/synth) as a complete model: its node networks fitted to the
// analytic motion once and cached as an ordinary bundle, so built-in and trained scenes are
// served through the same code. No LibTorch in this header.
#include <string>

#include "mhg/cli/logger.h"
#include "mhg/networks/fit.h"
#include "mhg/networks/model.h"

namespace mhg::networks {

struct BuiltInOptions {
  std::string scene = "robot_arm";
  unsigned seed = 1;
  size_t gaussians = 20000;
  int shDegree = 3;
  int nodes = 64;  // branching only
  NetworkConfig network;
  int fitSteps = 1500;
  std::string cacheDir;  // empty: no cache
};

// From the cache when present, else fitted (and cached).
Model builtInModel(const BuiltInOptions& options, const Logger& log, FitReport* report = nullptr);

}  // namespace mhg::networks
