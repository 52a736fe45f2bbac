// The node networks' dense layers at batch size one, on the packed layout of
// packed_networks.h: each layer's weights input-major in column blocks of kBlock outputs (and
// blocks of kTail for what is left, so the 12 outputs of a head cost 16 columns, not 64), so
// one pass over a block streams its weights in order while its accumulators stay in
// registers. Serving is bound by reading the weights (62 KB a node at 64 wide), so the
// kernel's job is to stream them at the cache's rate.
//
// Compiled once per instruction set by mhg/math/simd_instances.inc (MHG_SIMD_TARGET,
// kVectorBytes). Needs <cstddef> and PackedLayer before it.

#define MHG_SIMD_INLINE MHG_SIMD_TARGET __attribute__((always_inline)) inline

typedef float V __attribute__((vector_size(kVectorBytes)));
constexpr int kLanes = kVectorBytes / sizeof(float);

// y[0, Width) = relu?(b + sum_i x[i] W[i][0, Width)) for one column block.
template <int Width, bool Relu>
MHG_SIMD_INLINE void block(int in, const float* x, const float* w, const float* b, float* y) {
  constexpr int kPer = Width / kLanes;
  V acc[kPer];
  for (int v = 0; v < kPer; ++v) acc[v] = *reinterpret_cast<const V*>(b + v * kLanes);
  for (int i = 0; i < in; ++i) {
    const float xi = x[i];
    const V* row = reinterpret_cast<const V*>(w + static_cast<ptrdiff_t>(i) * Width);
    for (int v = 0; v < kPer; ++v) acc[v] += xi * row[v];
  }
  for (int v = 0; v < kPer; ++v) {
    if (Relu) acc[v] = acc[v] > 0.0f ? acc[v] : V{};
    *reinterpret_cast<V*>(y + v * kLanes) = acc[v];
  }
}

template <bool Relu>
MHG_SIMD_INLINE void layerOf(const PackedLayer& layer, const float* x, float* y) {
  const float* w = layer.weights;
  int column = 0;
  for (; column + kBlock <= layer.outPadded; column += kBlock, w += static_cast<ptrdiff_t>(layer.in) * kBlock)
    block<kBlock, Relu>(layer.in, x, w, layer.bias + column, y + column);
  for (; column < layer.outPadded; column += kTail, w += static_cast<ptrdiff_t>(layer.in) * kTail)
    block<kTail, Relu>(layer.in, x, w, layer.bias + column, y + column);
}

// Every layer of one network: `x` the encoded input, `a` and `b` scratch of the widest padded
// layer (all 32-byte aligned); the last layer's outputs end in `out`.
MHG_SIMD_TARGET void forward(const PackedLayer* layers, int count, const float* x, float* a, float* b, float* out) {
  const float* in = x;
  for (int l = 0; l < count; ++l) {
    const bool last = l + 1 == count;
    float* y = last ? out : (l % 2 == 0 ? a : b);
    if (last)
      layerOf<false>(layers[l], in, y);
    else
      layerOf<true>(layers[l], in, y);
    in = y;
  }
}

#undef MHG_SIMD_INLINE
