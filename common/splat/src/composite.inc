// The compositing of one 8x8 bin, forward and backward, with the bin's rows cut into vectors
// (GCC vector extensions): one splat is tested against a whole row at once, and lanes outside
// its box, past their stop point or under the alpha threshold are masked off, so every pixel
// still runs the reference's front-to-back loop over the same splats in the same order.
//
// Compiled once per instruction set by mhg/math/simd_instances.inc (MHG_SIMD_TARGET,
// kVectorBytes): every function here is defined per instruction set, so no copy compiled for a
// wider one can stand in for a baseline one. Needs <algorithm>, <cmath>, <cstdint>, "mhg/splat/rasterizer.h" (the
// thresholds), BinRect, kBinSide and kSplatGrads before it.

#define MHG_SIMD_INLINE MHG_SIMD_TARGET __attribute__((always_inline)) inline

// One vector of T, and the comparison mask that goes with it (0 or all ones per lane).
template <typename T>
struct Lanes;
template <>
struct Lanes<float> {
  typedef float V __attribute__((vector_size(kVectorBytes)));
  typedef int32_t M __attribute__((vector_size(kVectorBytes)));
};
template <>
struct Lanes<double> {
  typedef double V __attribute__((vector_size(kVectorBytes)));
  typedef int64_t M __attribute__((vector_size(kVectorBytes)));
};
typedef uint64_t Bits __attribute__((vector_size(kVectorBytes)));

template <typename T>
constexpr int kLanes = kVectorBytes / sizeof(T);
template <typename T>
constexpr int kPerRow = kBinSide / kLanes<T>;  // vectors per bin row
static_assert(kBinSide % (kVectorBytes / sizeof(double)) == 0);

template <class M>
MHG_SIMD_INLINE bool any(M m) {
  const Bits bits = (Bits)m;
  uint64_t r = 0;
  for (size_t i = 0; i < kVectorBytes / 8; ++i) r |= bits[i];
  return r != 0;
}

template <typename T, class V>
MHG_SIMD_INLINE T sum(V v) {
  T s = v[0];
  for (int i = 1; i < kLanes<T>; ++i) s += v[i];
  return s;
}

template <class V, typename T>
MHG_SIMD_INLINE V broadcast(T s) {
  return V{} + s;
}

// Lane-wise m ? a : b and m ? a : 0, as bit operations: every instruction set has those at
// any vector width, where a vector ?: may fall back to lane-by-lane code.
template <class V, class M>
MHG_SIMD_INLINE V select(M m, V a, V b) {
  return (V)(((M)a & m) | ((M)b & ~m));
}
template <class V, class M>
MHG_SIMD_INLINE V keep(M m, V a) {
  return (V)((M)a & m);
}

// The x offsets in a bin row of the lanes of its r-th vector.
template <typename T>
MHG_SIMD_INLINE typename Lanes<T>::V laneX(int r) {
  typename Lanes<T>::V v{};
  for (int i = 0; i < kLanes<T>; ++i) v[i] = T(r * kLanes<T> + i);
  return v;
}

// exp on floats (Cephes' expf: 2^n times a polynomial on [-ln2/2, ln2/2], within 2 ulp of
// expf), so the exponent stays in vector registers.
MHG_SIMD_INLINE Lanes<float>::V expLanes(Lanes<float>::V x) {
  using V = Lanes<float>::V;
  using M = Lanes<float>::M;
  x = select(x < -87.0f, broadcast<V>(-87.0f), x);
  x = select(x > 88.0f, broadcast<V>(88.0f), x);
  // Adding 1.5 * 2^23 rounds to an integer and leaves it in the low mantissa bits.
  const V magic = broadcast<V>(12582912.0f);
  const V shifted = x * 1.44269504088896341f + magic;
  const V n = shifted - magic;
  const V r = x - n * 0.693359375f - n * -2.12194440e-4f;
  V p = 1.9875691500e-4f * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  p = p * r * r + r + 1.0f;
  const M bits = ((M)shifted - (M)magic + 127) << 23;
  return p * (V)bits;
}

// In double (gradient checks) the library's exp, lane by lane.
MHG_SIMD_INLINE Lanes<double>::V expLanes(Lanes<double>::V x) {
  for (int i = 0; i < kLanes<double>; ++i) x[i] = std::exp(x[i]);
  return x;
}

// One splat over a bin: the rows it can reach, and per vector of a row its lanes' mask, x
// offsets and the x part of the exponent.
template <typename T, class P>
struct SplatRows {
  using V = typename Lanes<T>::V;
  using M = typename Lanes<T>::M;
  int ya, yb, ra, rb;  // rows [ya, yb), vectors [ra, rb) of each row
  M reach[kPerRow<T>];
  V dx[kPerRow<T>], ax[kPerRow<T>];
  MHG_SIMD_INLINE SplatRows(const BinRect& b, const P& p) {
    ya = std::max(p.pixelY0 - b.y0, 0);
    yb = std::min(p.pixelY1 - b.y0, b.h);
    const int xa = std::max(p.pixelX0 - b.x0, 0), xb = std::min(p.pixelX1 - b.x0, b.w);
    ra = xa / kLanes<T>;
    rb = xb > xa ? (xb - 1) / kLanes<T> + 1 : ra;
    for (int r = ra; r < rb; ++r) {
      const V lane = laneX<T>(r);
      reach[r] = (lane >= T(xa)) & (lane < T(xb));
      dx[r] = p.x - (lane + (T(b.x0) + T(0.5)));
      ax[r] = p.conicA * dx[r] * dx[r];
    }
  }
  MHG_SIMD_INLINE T dy(const BinRect& b, const P& p, int y) const { return p.y - (T(b.y0 + y) + T(0.5)); }
  MHG_SIMD_INLINE V power(const P& p, int r, T dyy) const {
    return T(-0.5) * (ax[r] + p.conicC * dyy * dyy) - p.conicB * dx[r] * dyy;
  }
};

// Front to back over list[begin, stop): writes colour over bg, alpha and, per pixel, the list
// index where its walk ended (stop if it never saturated).
template <typename T, class P>
MHG_SIMD_TARGET void compositeForward(const BinRect& b, const P* splats, const uint32_t* list, uint32_t begin,
                                      uint32_t stop, const T bg[3], T* color, T* alpha, uint32_t* contributors) {
  using V = typename Lanes<T>::V;
  using M = typename Lanes<T>::M;
  constexpr int L = kLanes<T>, R = kPerRow<T>, N = kBinSide * R;  // vector v is row v / R
  V trans[N], C[3][N];
  M active[N];
  uint32_t end[kBinSide * kBinSide];
  for (int v = 0; v < N; ++v) {
    trans[v] = broadcast<V>(T(1));
    C[0][v] = C[1][v] = C[2][v] = V{};
    active[v] = v / R < b.h ? (laneX<T>(v % R) < T(b.w)) : M{};
  }
  for (uint32_t& e : end) e = stop;
  int remaining = b.w * b.h;
  for (uint32_t k = begin; k < stop && remaining > 0; ++k) {
    const P& p = splats[list[k]];
    const SplatRows<T, P> s(b, p);
    for (int y = s.ya; y < s.yb; ++y) {
      const T dy = s.dy(b, p, y);
      for (int r = s.ra; r < s.rb; ++r) {
        const int v = y * R + r;
        M m = s.reach[r] & active[v];
        if (!any(m)) continue;
        const V power = s.power(p, r, dy);
        m &= (power <= T(0)) & (power >= p.powerMin);
        V a = p.opacity * expLanes(power);
        a = select(a < T(kMaxAlpha), a, broadcast<V>(T(kMaxAlpha)));
        m &= a >= T(kMinAlpha);
        if (!any(m)) continue;
        const V next = trans[v] * (T(1) - a);
        const M saturated = m & (next < T(kMinTransmittance));
        if (any(saturated)) {
          for (int i = 0; i < L; ++i)
            if (saturated[i]) {
              end[y * kBinSide + r * L + i] = k;
              --remaining;
            }
          active[v] &= ~saturated;
          m &= ~saturated;
        }
        const V w = keep(m, a * trans[v]);
        for (int c = 0; c < 3; ++c) C[c][v] += w * p.color[c];
        trans[v] = select(m, next, trans[v]);
      }
    }
  }
  for (int y = 0; y < b.h; ++y)
    for (int x = 0; x < b.w; ++x) {
      const int v = y * R + x / L, i = x % L;
      const size_t pix = b.pixel(x, y);
      for (int c = 0; c < 3; ++c) color[3 * pix + c] = C[c][v][i] + trans[v][i] * bg[c];
      alpha[pix] = 1 - trans[v][i];
      contributors[pix] = end[y * kBinSide + x];
    }
}

// Back to front from each pixel's end of walk: adds to g (kSplatGrads per splat) the
// gradients of the 2D splat parameters: colour (3), opacity, mean (2), conic (3).
template <typename T, class P>
MHG_SIMD_TARGET void compositeBackward(const BinRect& b, const P* splats, const uint32_t* list, uint32_t begin,
                                       const T* alpha, const uint32_t* contributors, const T* dColor, const T bg[3],
                                       T* g) {
  using V = typename Lanes<T>::V;
  using M = typename Lanes<T>::M;
  using I = decltype(M{}[0]);
  constexpr int L = kLanes<T>, R = kPerRow<T>, N = kBinSide * R;
  V trans[N], finalT[N], bgDot[N], behind[3][N], lastAlpha[N], lastColor[3][N], dPix[3][N];
  M end[N];
  for (int v = 0; v < N; ++v) {
    trans[v] = bgDot[v] = lastAlpha[v] = V{};
    end[v] = M{};
    for (int c = 0; c < 3; ++c) behind[c][v] = lastColor[c][v] = dPix[c][v] = V{};
  }
  uint32_t last = begin;  // walk back from the furthest any pixel composited
  for (int y = 0; y < b.h; ++y)
    for (int x = 0; x < b.w; ++x) {
      const int v = y * R + x / L, i = x % L;
      const size_t pix = b.pixel(x, y);
      trans[v][i] = 1 - alpha[pix];
      for (int c = 0; c < 3; ++c) dPix[c][v][i] = dColor[3 * pix + c];
      bgDot[v][i] = bg[0] * dPix[0][v][i] + bg[1] * dPix[1][v][i] + bg[2] * dPix[2][v][i];
      end[v][i] = static_cast<I>(contributors[pix]);
      last = std::max(last, contributors[pix]);
    }
  for (int v = 0; v < N; ++v) finalT[v] = trans[v];
  for (uint32_t k = last; k-- > begin;) {
    const uint32_t id = list[k];
    const P& p = splats[id];
    const SplatRows<T, P> s(b, p);
    const I kk = static_cast<I>(k);
    V acc[kSplatGrads] = {};
    bool touched = false;
    for (int y = s.ya; y < s.yb; ++y) {
      const T dy = s.dy(b, p, y);
      for (int r = s.ra; r < s.rb; ++r) {
        const int v = y * R + r;
        M m = s.reach[r] & (kk < end[v]);
        if (!any(m)) continue;
        const V power = s.power(p, r, dy);
        m &= (power <= T(0)) & (power >= p.powerMin);
        const V G = expLanes(power);
        const V raw = p.opacity * G;
        const V a = select(raw < T(kMaxAlpha), raw, broadcast<V>(T(kMaxAlpha)));
        m &= a >= T(kMinAlpha);
        if (!any(m)) continue;
        touched = true;
        const V inv = T(1) / (T(1) - a);
        const V tr = select(m, trans[v] * inv, trans[v]);  // transmittance in front of this splat
        trans[v] = tr;
        V dAlpha{};
        for (int c = 0; c < 3; ++c) {
          const V bh = select(m, lastAlpha[v] * lastColor[c][v] + (T(1) - lastAlpha[v]) * behind[c][v], behind[c][v]);
          behind[c][v] = bh;
          lastColor[c][v] = select(m, broadcast<V>(p.color[c]), lastColor[c][v]);
          dAlpha += (p.color[c] - bh) * dPix[c][v];
          acc[c] += keep(m, a * tr * dPix[c][v]);
        }
        lastAlpha[v] = select(m, a, lastAlpha[v]);
        dAlpha = dAlpha * tr - finalT[v] * inv * bgDot[v];
        const M shaped = m & (raw < T(kMaxAlpha));  // clamped: no gradient to opacity or shape
        acc[3] += keep(shaped, G * dAlpha);
        const V dPower = keep(shaped, p.opacity * G * dAlpha);
        const V dx = s.dx[r];
        acc[4] += dPower * -(p.conicA * dx + p.conicB * dy);
        acc[5] += dPower * -(p.conicC * dy + p.conicB * dx);
        acc[6] += dPower * T(-0.5) * dx * dx;
        acc[7] += dPower * -dx * dy;
        acc[8] += dPower * (T(-0.5) * dy * dy);
      }
    }
    if (touched)
      for (int q = 0; q < kSplatGrads; ++q) g[kSplatGrads * id + q] += sum<T>(acc[q]);
  }
}

#undef MHG_SIMD_INLINE
