#pragma once
// Fits node networks to a known local motion (a built-in scene's analytic motion), so
// built-in and trained scenes are served through the same network path.
#include "mhg/hierarchy/motion_model.h"
#include "mhg/hierarchy/motion_tree.h"
#include "mhg/server/model_store.h"

namespace mhg::server {

struct FitOptions {
  NetworkConfig network;
  InputNormalization normalization;
  int steps = 1500;
  int times = 64;  // node times sampled in [0, 1]
  unsigned seed = 1;
  double extent = 1.0;  // scene size, for the relative position error
};

// Returns the fitted bank; fills `report` with its error against `target` over the whole chain.
NetworkBank fitNetworks(const MotionTree& tree, std::shared_ptr<const LocalMotionModel> target,
                        const FitOptions& options, const Logger& log, FitReport* report);

// Largest |T| of `model` over sampled times: the translation range T of paper Sec. 4.1.
double maxTranslation(const MotionTree& tree, std::shared_ptr<const LocalMotionModel> model);

}  // namespace mhg::server
