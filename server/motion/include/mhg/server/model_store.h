#pragma once
// Loading what the server serves: a trained model bundle (--model) or a built-in scene
// (--scene) whose node networks are fitted to its analytic motion once and cached as a
// bundle. No LibTorch in this header.
#include <functional>
#include <memory>
#include <string>

#include "mhg/bundle/model_bundle.h"
#include "mhg/hierarchy/node_network.h"

namespace mhg::server {

struct ServedModel {
  ModelBundle bundle;
  std::shared_ptr<const NetworkBank> networks;
};

// How well the fitted networks reproduce the analytic motion (over the whole chain).
struct FitReport {
  double maxRotationErrorDeg = 0.0;   // per node, local rotation
  double meanRotationErrorDeg = 0.0;
  double maxPositionError = 0.0;      // anchor's global position, relative to the scene extent
  double meanPositionError = 0.0;
  double seconds = 0.0;
  int steps = 0;
};

struct BuiltInOptions {
  std::string scene = "robot_arm";
  unsigned seed = 1;
  size_t gaussians = 20000;
  int shDegree = 3;
  int nodes = 64;           // branching only
  NetworkConfig network;
  int fitSteps = 1500;
  std::string cacheDir;     // empty: no cache
};

using Logger = std::function<void(const std::string&)>;

// Reads bundle.json, gaussians.ply and networks.pt; throws FormatError naming the file.
ServedModel loadModel(const std::string& dir);
// Writes a whole bundle, networks included.
void saveModel(const std::string& dir, const ServedModel& model);
// Reads networks.pt for a bundle of `nodes` nodes and `config`; throws FormatError.
NetworkBank readNetworks(const std::string& path, const NetworkConfig& config, const InputNormalization& norm,
                         int nodes);
void writeNetworks(const std::string& path, const NetworkBank& bank);

// The built-in scene as a served model: from the cache when present, else fitted (and cached).
ServedModel builtInModel(const BuiltInOptions& options, const Logger& log, FitReport* report = nullptr);

}  // namespace mhg::server
