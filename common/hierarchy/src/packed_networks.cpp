#include "packed_networks.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>

#include "mhg/math/simd.h"

namespace mhg {

#define MHG_SIMD_KERNELS "network_kernels.inc"
#include "mhg/math/simd_instances.inc"

namespace {

int roundUp(int n, int to) { return (n + to - 1) / to * to; }

}  // namespace

void PackedNetworks::Free::operator()(float* p) const { std::free(p); }

PackedNetworks::PackedNetworks(const std::vector<NodeNetwork>& networks) {
  layersPerNode_ = networks.empty() ? 0 : static_cast<int>(networks.front().layers.size());
  size_t floats = 0;
  for (const NodeNetwork& net : networks)
    for (const DenseLayer& l : net.layers) {
      const int padded = roundUp(l.out, kTail);
      floats += static_cast<size_t>(l.in) * padded + padded;
      widest_ = std::max({widest_, padded, roundUp(l.in, kTail)});
    }
  const size_t bytes = std::max<size_t>(64, (floats * sizeof(float) + 63) / 64 * 64);  // aligned_alloc's rule
  void* memory = std::aligned_alloc(64, bytes);
  if (!memory) throw std::bad_alloc();
  storage_.reset(static_cast<float*>(memory));
  float* at = storage_.get();
  std::memset(at, 0, floats * sizeof(float));
  for (const NodeNetwork& net : networks)
    for (const DenseLayer& l : net.layers) {
      PackedLayer p;
      p.in = l.in;
      p.outPadded = roundUp(l.out, kTail);
      // Column blocks of kBlock, then of kTail; within a block, input-major.
      p.weights = at;
      int column = 0;
      while (column < p.outPadded) {
        const int width = column + kBlock <= p.outPadded ? kBlock : kTail;
        for (int i = 0; i < l.in; ++i)
          for (int c = 0; c < width && column + c < l.out; ++c)
            at[static_cast<size_t>(i) * width + c] = l.weight[static_cast<size_t>(column + c) * l.in + i];
        at += static_cast<size_t>(l.in) * width;
        column += width;
      }
      p.bias = at;
      std::copy(l.bias.begin(), l.bias.end(), at);
      at += p.outPadded;
      layers_.push_back(p);
    }
}

void forwardPacked(const PackedNetworks& packed, int node, const float* x, int inputDim, float* out) {
  // Scratch per thread, aligned for the kernels; concurrent frames never share it.
  struct Scratch {
    alignas(64) float in[1088], a[1088], b[1088], out[1088];
  };
  thread_local Scratch s;
  if (packed.widest() > 1088) throw std::length_error("node network wider than 1088");
  std::copy(x, x + inputDim, s.in);
#ifdef MHG_AVX2_KERNELS
  if (wideSimd())
    avx2::forward(packed.layers(node), packed.layersPerNode(), s.in, s.a, s.b, s.out);
  else
#endif
    portable::forward(packed.layers(node), packed.layersPerNode(), s.in, s.a, s.b, s.out);
  std::copy(s.out, s.out + NetworkConfig::kOutputDim, out);
}

}  // namespace mhg
