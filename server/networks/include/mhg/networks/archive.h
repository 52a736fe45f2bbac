#pragma once
// networks.pt, the node networks of a bundle as a LibTorch archive: per layer l, tensors
// "layer<l>.weight" [nodes, out, in] and "layer<l>.bias" [nodes, out], float32
// (docs/FORMAT.md). No LibTorch in this header.
#include <string>

#include "mhg/hierarchy/node_network.h"

namespace mhg::networks {

// Reads the networks of a bundle of `nodes` nodes and `config`; throws FormatError naming
// the file and what does not match.
NetworkBank readNetworks(const std::string& path, const NetworkConfig& config, const InputNormalization& norm,
                         int nodes);
// Written under a temporary name and renamed into place.
void writeNetworks(const std::string& path, const NetworkBank& bank);

}  // namespace mhg::networks
