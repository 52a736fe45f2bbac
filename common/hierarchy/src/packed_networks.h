#pragma once
// The node networks laid out for serving: every node's layers in one 64-byte aligned buffer,
// in node order, each layer's weights input-major in column blocks (network_kernels.inc), so
// a frame's pass over all nodes reads one stream front to back. Weights are float32 or
// binary16 (half the bytes to stream; biases stay float32). Built once from the networks;
// immutable after, so any number of frames read it at once.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "mhg/hierarchy/node_network.h"
#include "mhg/math/simd.h"

namespace mhg {

// Columns a kernel block covers (64 a hidden layer of 64, 16 the rest of a layer).
constexpr int kBlock = 64;
constexpr int kTail = 16;

struct PackedLayer {
  int in = 0;
  int outPadded = 0;              // out rounded up to kTail; the padding's weights and biases are 0
  const void* weights = nullptr;  // float or binary16 (uint16_t), as the networks' precision
  const float* bias = nullptr;
};

class PackedNetworks {
 public:
  // Throws std::invalid_argument when a weight is beyond binary16's range (65504) and
  // `precision` is Float16.
  PackedNetworks(const std::vector<NodeNetwork>& networks, WeightPrecision precision);

  const PackedLayer* layers(int node) const { return &layers_[static_cast<size_t>(node) * layersPerNode_]; }
  int layersPerNode() const { return layersPerNode_; }
  WeightPrecision precision() const { return precision_; }
  // The kernels' instruction set, mhg::simdLevel() when packed: read once, not per node.
  SimdLevel simdLevel() const { return level_; }
  // Floats of the widest padded layer output or input (scratch size).
  int widest() const { return widest_; }

 private:
  struct Free {
    void operator()(unsigned char* p) const;
  };
  std::unique_ptr<unsigned char[], Free> storage_;
  std::vector<PackedLayer> layers_;
  WeightPrecision precision_;
  SimdLevel level_;
  int layersPerNode_ = 0;
  int widest_ = 0;
};

// out[kOutputDim] = the network's outputs for the encoded input `x` (inputDim floats), on the
// kernels of packed.simdLevel().
void forwardPacked(const PackedNetworks& packed, int node, const float* x, int inputDim, float* out);

}  // namespace mhg
