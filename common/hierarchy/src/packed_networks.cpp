#include "packed_networks.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <stdexcept>
#include <string>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif
#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "mhg/math/half.h"
#include "mhg/math/simd.h"

namespace mhg {

// The networks are the one kernel wide enough to gain from 64-byte vectors.
#define MHG_SIMD_WITH_AVX512 1
#define MHG_SIMD_KERNELS "network_kernels.inc"
#include "mhg/math/simd_instances.inc"

namespace {

int roundUp(int n, int to) { return (n + to - 1) / to * to; }

// Every layer's weights and biases start on 64 bytes, as the widest kernels' vector loads need.
constexpr size_t kAlign = 64;
constexpr size_t kHugePage = size_t(2) << 20;
size_t alignUp(size_t bytes) { return (bytes + kAlign - 1) / kAlign * kAlign; }
unsigned char* alignUp(unsigned char* p) {
  return p + (alignUp(reinterpret_cast<uintptr_t>(p)) - reinterpret_cast<uintptr_t>(p));
}

template <typename T>
T stored(float w);
template <>
float stored<float>(float w) {
  return w;
}
template <>
uint16_t stored<uint16_t>(float w) {
  return halfBits(w);
}

// Lays out one layer at `at` (its weights, then its biases); returns the byte after it.
template <typename T>
unsigned char* pack(const DenseLayer& l, unsigned char* at, PackedLayer* p) {
  p->in = l.in;
  p->outPadded = roundUp(l.out, kTail);
  // Column blocks of kBlock, then of kTail; within a block, input-major.
  T* w = reinterpret_cast<T*>(at);
  p->weights = w;
  int column = 0;
  while (column < p->outPadded) {
    const int width = column + kBlock <= p->outPadded ? kBlock : kTail;
    for (int i = 0; i < l.in; ++i)
      for (int c = 0; c < width && column + c < l.out; ++c)
        w[static_cast<size_t>(i) * width + c] = stored<T>(l.weight[static_cast<size_t>(column + c) * l.in + i]);
    w += static_cast<size_t>(l.in) * width;
    column += width;
  }
  float* bias = reinterpret_cast<float*>(alignUp(reinterpret_cast<unsigned char*>(w)));
  p->bias = bias;
  std::copy(l.bias.begin(), l.bias.end(), bias);
  return alignUp(reinterpret_cast<unsigned char*>(bias + p->outPadded));
}

}  // namespace

void PackedNetworks::Free::operator()(unsigned char* p) const { std::free(p); }

PackedNetworks::PackedNetworks(const std::vector<NodeNetwork>& networks, WeightPrecision precision)
    : precision_(precision), level_(mhg::simdLevel()) {
  const size_t weightBytes = precision == WeightPrecision::Float16 ? sizeof(uint16_t) : sizeof(float);
  layersPerNode_ = networks.empty() ? 0 : static_cast<int>(networks.front().layers.size());
  size_t bytes = 0;
  for (size_t n = 0; n < networks.size(); ++n)
    for (const DenseLayer& l : networks[n].layers) {
      const int padded = roundUp(l.out, kTail);
      bytes += alignUp(static_cast<size_t>(l.in) * padded * weightBytes) + alignUp(padded * sizeof(float));
      widest_ = std::max({widest_, padded, roundUp(l.in, kTail)});
      if (precision == WeightPrecision::Float16)
        for (float w : l.weight)
          if (!(std::abs(w) <= 65504.0f))
            throw std::invalid_argument("node " + std::to_string(n) + " has a weight (" + std::to_string(w) +
                                        ") beyond float16's range");
    }
  // Large buffers on huge pages where the kernel offers them (Linux's THP in madvise mode):
  // a step touches every page of the weights, 8K of 4 KB pages at 1024 nodes in float16.
  const size_t align = bytes >= kHugePage ? kHugePage : kAlign;
  bytes = (std::max(kAlign, bytes) + align - 1) / align * align;  // a multiple: aligned_alloc's rule
  void* memory = std::aligned_alloc(align, bytes);
  if (!memory) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
  if (align == kHugePage) madvise(memory, bytes, MADV_HUGEPAGE);  // a hint: failure costs nothing
#endif
  storage_.reset(static_cast<unsigned char*>(memory));
  unsigned char* at = storage_.get();
  std::memset(at, 0, bytes);
  for (const NodeNetwork& net : networks)
    for (const DenseLayer& l : net.layers) {
      PackedLayer p;
      at = precision == WeightPrecision::Float16 ? pack<uint16_t>(l, at, &p) : pack<float>(l, at, &p);
      layers_.push_back(p);
    }
}

namespace {

// Scratch per thread, aligned for the kernels; concurrent frames never share it.
struct Scratch {
  alignas(64) float in[1088], a[1088], b[1088], out[1088];
};

// One network on the copy of the kernels for `level`, weights of type T.
template <typename T>
void forwardOn(SimdLevel level, const PackedLayer* layers, int count, Scratch& s) {
#ifdef MHG_AVX512_KERNELS
  if (level == SimdLevel::Avx512) return avx512::forward<T>(layers, count, s.in, s.a, s.b, s.out);
#endif
#ifdef MHG_AVX2_KERNELS
  if (level == SimdLevel::Avx2) return avx2::forward<T>(layers, count, s.in, s.a, s.b, s.out);
#endif
  portable::forward<T>(layers, count, s.in, s.a, s.b, s.out);
}

}  // namespace

void forwardPacked(const PackedNetworks& packed, int node, const float* x, int inputDim, float* out) {
  thread_local Scratch s;
  if (packed.widest() > 1088) throw std::length_error("node network wider than 1088");
  std::copy(x, x + inputDim, s.in);
  if (packed.precision() == WeightPrecision::Float16)
    forwardOn<uint16_t>(packed.simdLevel(), packed.layers(node), packed.layersPerNode(), s);
  else
    forwardOn<float>(packed.simdLevel(), packed.layers(node), packed.layersPerNode(), s);
  std::copy(s.out, s.out + NetworkConfig::kOutputDim, out);
}

}  // namespace mhg
