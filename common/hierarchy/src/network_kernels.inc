// The node networks' dense layers at batch size one, on the packed layout of
// packed_networks.h: each layer's weights input-major in column blocks of kBlock outputs (and
// blocks of kTail for what is left, so the 12 outputs of a head cost 16 columns, not 64), so
// one pass over a block streams its weights in order while its accumulators stay in
// registers. Serving is bound by reading the weights (62 KB a node at 64 wide in float32,
// half that in binary16), so the kernel's job is to stream them at the memory's rate: it
// prefetches kPrefetchAhead bytes ahead, which runs on into the next node's weights (the
// layout's order) and so covers the gap between two nodes' kernels, where the hardware's
// prefetchers stall (1024 nodes: 1.8x faster).
// Every copy makes the same sums in the same order without fused multiply-adds and widens
// binary16 exactly, so they agree bit for bit.
//
// Compiled once per instruction set by mhg/math/simd_instances.inc (MHG_SIMD_TARGET,
// kVectorBytes, MHG_SIMD_LEVEL). Needs <cstddef>, <cstdint>, <immintrin.h> on x86-64 and
// PackedLayer before it; layers 64-byte aligned (packed_networks.cpp).

#define MHG_SIMD_INLINE MHG_SIMD_TARGET __attribute__((always_inline)) inline

typedef float V __attribute__((vector_size(kVectorBytes)));
typedef uint32_t U __attribute__((vector_size(kVectorBytes)));
constexpr int kLanes = kVectorBytes / sizeof(float);
constexpr size_t kPrefetchAhead = 12288;

// kLanes weights from `w` as floats.
MHG_SIMD_INLINE V load(const float* w) { return *reinterpret_cast<const V*>(w); }

MHG_SIMD_INLINE V load(const uint16_t* h) {
#if MHG_SIMD_LEVEL == 2
  // The zero-masked form: GCC 12 warns of the plain one's undefined pass-through operand.
  return reinterpret_cast<V>(_mm512_maskz_cvtph_ps(0xffff, _mm256_load_si256(reinterpret_cast<const __m256i*>(h))));
#elif MHG_SIMD_LEVEL == 1
  return reinterpret_cast<V>(_mm256_cvtph_ps(_mm_load_si128(reinterpret_cast<const __m128i*>(h))));
#else
  // mhg::halfValue on a vector: the magnitude's bits under float's exponent read as a float
  // 2^112 too small, one exact multiply, then the sign. Weights are finite.
  U u;
  for (int k = 0; k < kLanes; ++k) u[k] = h[k];
  const V magnitude = reinterpret_cast<V>((u & 0x7fffu) << 13) * 0x1p112f;
  return reinterpret_cast<V>(reinterpret_cast<U>(magnitude) | ((u & 0x8000u) << 16));
#endif
}

// y[0, Width) = relu?(b + sum_i x[i] W[i][0, Width)) for one column block. Prefetching past
// the buffer's end is harmless: a prefetch never faults.
template <int Width, bool Relu, typename T>
MHG_SIMD_INLINE void block(int in, const float* x, const T* w, const float* b, float* y) {
  constexpr int kPer = Width / kLanes;
  V acc[kPer];
  for (int v = 0; v < kPer; ++v) acc[v] = *reinterpret_cast<const V*>(b + v * kLanes);
  for (int i = 0; i < in; ++i) {
    const float xi = x[i];
    const T* row = w + static_cast<ptrdiff_t>(i) * Width;
    for (size_t line = 0; line < Width * sizeof(T); line += 64)
      __builtin_prefetch(reinterpret_cast<const char*>(row) + kPrefetchAhead + line);
    for (int v = 0; v < kPer; ++v) acc[v] += xi * load(row + v * kLanes);
  }
  for (int v = 0; v < kPer; ++v) {
    if (Relu) acc[v] = acc[v] > 0.0f ? acc[v] : V{};
    *reinterpret_cast<V*>(y + v * kLanes) = acc[v];
  }
}

template <bool Relu, typename T>
MHG_SIMD_INLINE void layerOf(const PackedLayer& layer, const float* x, float* y) {
  const T* w = static_cast<const T*>(layer.weights);
  int column = 0;
  for (; column + kBlock <= layer.outPadded; column += kBlock, w += static_cast<ptrdiff_t>(layer.in) * kBlock)
    block<kBlock, Relu>(layer.in, x, w, layer.bias + column, y + column);
  for (; column < layer.outPadded; column += kTail, w += static_cast<ptrdiff_t>(layer.in) * kTail)
    block<kTail, Relu>(layer.in, x, w, layer.bias + column, y + column);
}

// Every layer of one network with weights of type T (float or binary16 bits): `x` the encoded
// input, `a` and `b` scratch of the widest padded layer (all 32-byte aligned); the last
// layer's outputs end in `out`.
template <typename T>
MHG_SIMD_TARGET void forward(const PackedLayer* layers, int count, const float* x, float* a, float* b, float* out) {
  const float* in = x;
  for (int l = 0; l < count; ++l) {
    const bool last = l + 1 == count;
    float* y = last ? out : (l % 2 == 0 ? a : b);
    if (last)
      layerOf<false, T>(layers[l], in, y);
    else
      layerOf<true, T>(layers[l], in, y);
    in = y;
  }
}

#undef MHG_SIMD_INLINE
