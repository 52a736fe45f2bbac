#pragma once
// A complete model bundle in memory (docs/FORMAT.md): hierarchy, Gaussians and metadata
// (mhg::ModelBundle, read by common/bundle) and the node networks (networks.pt). This is the
// one reader and writer of a whole bundle: mhg-train writes with writeModel what mhg-server
// --model reads with readModel. No LibTorch in this header.
#include <memory>
#include <string>

#include "mhg/bundle/model_bundle.h"
#include "mhg/hierarchy/node_network.h"

namespace mhg::networks {

struct Model {
  ModelBundle bundle;
  std::shared_ptr<const NetworkBank> networks;
};

// Reads bundle.json, gaussians.ply and networks.pt; throws FormatError naming the file.
Model readModel(const std::string& dir);
// Writes a whole bundle, networks included; each file is renamed into place once written.
void writeModel(const std::string& dir, const Model& model);

}  // namespace mhg::networks
