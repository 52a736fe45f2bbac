// The deformation network's blocks of points, forward and backward, as small matrix products
// on padded, row-major buffers (GCC vector extensions; fused_deform_net.cpp holds the layout).
//
// Compiled once per instruction set by mhg/math/simd_instances.inc (MHG_SIMD_TARGET,
// kVectorBytes). Needs <cstddef>, <cstring>, <utility> and BlockLayout before it.

#define MHG_SIMD_INLINE MHG_SIMD_TARGET __attribute__((always_inline)) inline

typedef float V __attribute__((vector_size(kVectorBytes)));
typedef float VU __attribute__((vector_size(kVectorBytes), aligned(4)));  // unaligned loads, stores
constexpr int kLanes = kVectorBytes / sizeof(float);
constexpr int kStrip = 16;                  // columns of C per tile
constexpr int kPerStrip = kStrip / kLanes;  // vectors per tile row
// Rows per tile: enough independent accumulators to cover the FMA latency, few enough to stay
// in registers (16 vector registers either way).
constexpr int kRows = kVectorBytes == 32 ? 6 : 3;
static_assert(kStripColumns % kStrip == 0);

// C[r][0, 16) (+)= sum_k A[r * aRow + k * aK] * B[k * ldb + (0, 16)] for r < Rows: added to
// C, or written over it (Over).
template <int Rows, bool Over>
MHG_SIMD_INLINE void tile(int K, const float* A, ptrdiff_t aRow, ptrdiff_t aK, const float* B, ptrdiff_t ldb, float* C,
                          ptrdiff_t ldc) {
  V acc[Rows][kPerStrip];
  for (int r = 0; r < Rows; ++r)
    for (int v = 0; v < kPerStrip; ++v) acc[r][v] = Over ? V{} : *reinterpret_cast<const VU*>(C + r * ldc + v * kLanes);
  for (int k = 0; k < K; ++k) {
    V b[kPerStrip];
    for (int v = 0; v < kPerStrip; ++v) b[v] = *reinterpret_cast<const VU*>(B + k * ldb + v * kLanes);
    for (int r = 0; r < Rows; ++r) {
      const float a = A[r * aRow + k * aK];
      for (int v = 0; v < kPerStrip; ++v) acc[r][v] += a * b[v];
    }
  }
  for (int r = 0; r < Rows; ++r)
    for (int v = 0; v < kPerStrip; ++v) *reinterpret_cast<VU*>(C + r * ldc + v * kLanes) = acc[r][v];
}

// The last M % kRows rows of a strip.
template <bool Over, int Rows = kRows - 1>
MHG_SIMD_INLINE void tileRest(int rows, int K, const float* A, ptrdiff_t aRow, ptrdiff_t aK, const float* B,
                              ptrdiff_t ldb, float* C, ptrdiff_t ldc) {
  if constexpr (Rows > 0) {
    if (rows == Rows) return tile<Rows, Over>(K, A, aRow, aK, B, ldb, C, ldc);
    tileRest<Over, Rows - 1>(rows, K, A, aRow, aK, B, ldb, C, ldc);
  }
}

// C (M x N) (+)= A (M x K, element (r, k) at A[r * aRow + k * aK]) B (K x N, row stride ldb);
// N a multiple of kStripColumns.
template <bool Over = false>
MHG_SIMD_TARGET void gemm(int M, int N, int K, const float* A, ptrdiff_t aRow, ptrdiff_t aK, const float* B,
                          ptrdiff_t ldb, float* C, ptrdiff_t ldc) {
  const int full = M - M % kRows;
  for (int r = 0; r < full; r += kRows)
    for (int c = 0; c < N; c += kStrip) tile<kRows, Over>(K, A + r * aRow, aRow, aK, B + c, ldb, C + r * ldc + c, ldc);
  for (int c = 0; c < N; c += kStrip)
    tileRest<Over>(M - full, K, A + full * aRow, aRow, aK, B + c, ldb, C + full * ldc + c, ldc);
}

// Rows of `rows` x `n` at `p` (row stride ld) set to `bias`.
MHG_SIMD_INLINE void fillRows(float* p, int rows, int n, ptrdiff_t ld, const float* bias) {
  for (int r = 0; r < rows; ++r) std::memcpy(p + r * ld, bias, sizeof(float) * n);
}

MHG_SIMD_TARGET void relu(float* p, int rows, int n, ptrdiff_t ld) {
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < n; c += kLanes) {
      VU* v = reinterpret_cast<VU*>(p + r * ld + c);
      const V x = *v;
      *v = x > 0 ? x : V{};
    }
}

// g *= (h > 0), lane by lane: the ReLU's derivative at its output h.
MHG_SIMD_TARGET void reluBackward(float* g, const float* h, int rows, int n, ptrdiff_t ldg, ptrdiff_t ldh) {
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < n; c += kLanes) {
      VU* gv = reinterpret_cast<VU*>(g + r * ldg + c);
      const V hv = *reinterpret_cast<const VU*>(h + r * ldh + c);
      const V x = *gv;
      *gv = hv > 0 ? x : V{};
    }
}

// Forward of one block: `act` holds its rows' encodings (L.rowPitch apart); fills every
// layer's outputs beside them and the head's 16 columns into `head` (L.headPitch apart).
MHG_SIMD_TARGET void forwardBlock(const BlockLayout& L, int rows, float* act, float* head) {
  for (int l = 0; l < L.layers; ++l) {
    float* out = act + L.hidden(l);
    fillRows(out, rows, L.width, L.rowPitch, L.bias[l]);
    for (const Piece& p : L.pieces[l])
      gemm(rows, L.width, p.k, act + p.rowOffset, L.rowPitch, 1, L.forward[l] + p.weightOffset, L.width, out,
           L.rowPitch);
    relu(out, rows, L.width, L.rowPitch);
  }
  fillRows(head, rows, kHeadColumns, kHeadColumns, L.headBias);
  gemm(rows, kHeadColumns, L.width, act + L.hidden(L.layers - 1), L.rowPitch, 1, L.headForward, kHeadColumns, head,
       kHeadColumns);
}

// Backward of one block: `dHead` (rows x 16, zero past the outputs) is the loss's gradient at
// the head; adds the weights' and biases' gradients into `grads` (GradLayout's order).
// `scratch` holds 2 x rows x L.width floats.
MHG_SIMD_TARGET void backwardBlock(const BlockLayout& L, int rows, const float* act, const float* dHead, float* scratch,
                                   const GradLayout& G, float* grads) {
  float* dPre = scratch;                  // the gradient at the current layer's pre-activation
  float* dIn = scratch + rows * L.width;  // at its input
  const float* last = act + L.hidden(L.layers - 1);
  gemm(kHeadColumns, L.width, rows, dHead, 1, kHeadColumns, last, L.rowPitch, grads + G.headWeight, L.width);
  for (int r = 0; r < rows; ++r)
    for (int j = 0; j < kHeadColumns; ++j) grads[G.headBias + j] += dHead[r * kHeadColumns + j];
  gemm<true>(rows, L.width, kHeadColumns, dHead, kHeadColumns, 1, L.headBackward, L.width, dPre, L.width);
  reluBackward(dPre, last, rows, L.width, L.width, L.rowPitch);
  for (int l = L.layers - 1; l >= 0; --l) {
    for (const Piece& p : L.pieces[l])
      gemm(L.width, p.k, rows, dPre, 1, L.width, act + p.rowOffset, L.rowPitch, grads + G.weight[l] + p.gradOffset,
           G.fanIn[l]);
    for (int r = 0; r < rows; ++r)
      for (int j = 0; j < L.width; ++j) grads[G.bias[l] + j] += dPre[r * L.width + j];
    if (l == 0) break;  // the encodings take no gradient
    gemm<true>(rows, L.width, L.width, dPre, L.width, 1, L.backward[l], L.width, dIn, L.width);
    reluBackward(dIn, act + L.hidden(l - 1), rows, L.width, L.width, L.rowPitch);
    std::swap(dPre, dIn);
  }
}

#undef MHG_SIMD_INLINE
