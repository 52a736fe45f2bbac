#include "mhg/splat/differentiable.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <numeric>
#include <string>

#include "gaussian_math.h"
#include "mhg/math/parallel.h"
#include "mhg/math/simd.h"
#include "mhg/splat/rasterizer.h"

namespace mhg::splat {

// A bin: pixels [x0, x0 + w) x [y0, y0 + h) of a W-wide image, at most 8x8.
struct BinRect {
  int x0 = 0, y0 = 0, w = 0, h = 0, W = 0;
  size_t pixel(int x, int y) const { return static_cast<size_t>(y0 + y) * W + x0 + x; }
};
constexpr int kBinSide = DifferentiableRasterizer<float>::kBin;
constexpr int kSplatGrads = 9;  // per splat in the backward's first step

#define MHG_SIMD_KERNELS "composite.inc"
#include "mhg/math/simd_instances.inc"

namespace {

// The compositing kernels for one instruction set.
template <typename T, class P>
struct Kernels {
  decltype(&portable::compositeForward<T, P>) forward;
  decltype(&portable::compositeBackward<T, P>) backward;
};

template <typename T, class P>
Kernels<T, P> kernels(bool wide) {
#ifdef MHG_AVX2_KERNELS
  if (wide) return {&avx2::compositeForward<T, P>, &avx2::compositeBackward<T, P>};
#endif
  return {&portable::compositeForward<T, P>, &portable::compositeBackward<T, P>};
}

// A positive depth as a key that orders as the depth does (positive floats order as their
// bits); double depths are ordered at float precision, which only gradient checks use.
template <typename T>
uint32_t depthKey(T depth) {
  const float f = static_cast<float>(depth);
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return bits;
}

// Reorders values by keys, ties kept in their order: an LSD radix sort in three passes of
// 11 bits, several times faster than std::stable_sort on the tens of thousands of splats
// sorted every iteration.
void stableSortByKey(std::vector<uint32_t>& values, std::vector<uint32_t>& keys) {
  constexpr int kBits = 11, kBuckets = 1 << kBits;
  std::vector<uint32_t> v2(values.size()), k2(keys.size());
  for (int shift = 0; shift < 32; shift += kBits) {
    uint32_t count[kBuckets + 1] = {};
    for (uint32_t k : keys) ++count[((k >> shift) & (kBuckets - 1)) + 1];
    for (int b = 0; b < kBuckets; ++b) count[b + 1] += count[b];
    for (size_t i = 0; i < keys.size(); ++i) {
      const uint32_t at = count[(keys[i] >> shift) & (kBuckets - 1)]++;
      k2[at] = keys[i];
      v2[at] = values[i];
    }
    keys.swap(k2);
    values.swap(v2);
  }
}

using detail::M2;
using detail::M23;
using detail::M3;
using detail::shBasis;
using detail::V3;

// Everything projection computes for one Gaussian, shared by the forward and the backward.
template <typename T>
struct Projection : detail::Ewa<T> {
  V3<T> x, v, dir;
  T dist = 0;
  Eigen::Matrix<T, 4, 1> q;  // normalised
  T qNorm = 1;
  V3<T> s;
  T color[3] = {0, 0, 0};
  bool colorClamped[3] = {false, false, false};
  T basis[16];
};

template <typename T>
Projection<T> project(const SplatInputs<T>& in, size_t i, const Camera& cam, T lowPass) {
  Projection<T> p;
  p.x = V3<T>(in.means[3 * i], in.means[3 * i + 1], in.means[3 * i + 2]);
  p.v = cam.R.cast<T>() * p.x + cam.t.cast<T>();
  const T* qr = &in.rotations[4 * i];
  p.qNorm = std::sqrt(qr[0] * qr[0] + qr[1] * qr[1] + qr[2] * qr[2] + qr[3] * qr[3]);
  if (!(p.qNorm > T(0))) return p;
  p.q = Eigen::Matrix<T, 4, 1>(qr[0], qr[1], qr[2], qr[3]) / p.qNorm;
  p.s = V3<T>(in.scales[3 * i], in.scales[3 * i + 1], in.scales[3 * i + 2]);
  static_cast<detail::Ewa<T>&>(p) = detail::ewa(p.v, p.q, p.s, cam, lowPass);
  if (!p.valid) return p;

  const V3<T> d = p.x - cam.position().cast<T>();
  p.dist = d.norm();
  p.dir = d / p.dist;
  const int K = shCoefficients(in.shDegree);
  shBasis<T>(in.shDegree, p.dir, p.basis);
  const T* sh = &in.sh[3 * K * i];
  for (int ch = 0; ch < 3; ++ch) {
    T sum = 0;
    for (int k = 0; k < K; ++k) sum += p.basis[k] * sh[3 * k + ch];
    sum += T(0.5);
    p.colorClamped[ch] = sum < T(0);
    p.color[ch] = std::max(sum, T(0));
  }
  return p;
}

}  // namespace

template <typename T>
DifferentiableRasterizer<T>::DifferentiableRasterizer(int threads, WorkerPool pool)
    : threads_(threads), pool_(std::move(pool)) {
  wide_ = wideSimd();
}

template <typename T>
BinRect DifferentiableRasterizer<T>::binRect(size_t t) const {
  BinRect b;
  b.W = cam_.width;
  b.x0 = static_cast<int>(t % tilesX_) * kBin;
  b.y0 = static_cast<int>(t / tilesX_) * kBin;
  b.w = std::min(cam_.width, b.x0 + kBin) - b.x0;
  b.h = std::min(cam_.height, b.y0 + kBin) - b.y0;
  return b;
}

template <typename T>
template <class Fn>
void DifferentiableRasterizer<T>::parallel(size_t n, size_t chunk, Fn fn) const {
  const int workers = threadCount(threads_);
  if (!pool_) {
    parallelForWorker(n, workers, chunk, fn);
    return;
  }
  std::atomic<size_t> next{0};
  pool_(workers, [&](int w) {
    for (size_t begin; (begin = next.fetch_add(chunk)) < n;)
      for (size_t i = begin, end = std::min(n, begin + chunk); i < end; ++i) fn(i, w);
  });
}

template <typename T>
const std::vector<T>& DifferentiableRasterizer<T>::forward(const SplatInputs<T>& in, const Camera& cam,
                                                           const T background[3], T lowPass) {
  in_ = in;
  cam_ = cam;
  lowPass_ = lowPass;
  for (int c = 0; c < 3; ++c) bg_[c] = background[c];
  const int W = cam.width, H = cam.height;
  const int tilesX16 = (W + kTileSize - 1) / kTileSize, tilesY16 = (H + kTileSize - 1) / kTileSize;
  tilesX_ = (W + kBin - 1) / kBin;
  tilesY_ = (H + kBin - 1) / kBin;
  const size_t n = in.count;

  projected_.assign(n, Projected());
  visible_.assign(n, 0);
  parallel(n, 2048, [&](size_t i, int) {
    const Projection<T> p = project(in, i, cam, lowPass);
    if (!p.valid) return;
    Projected& o = projected_[i];
    const T opacity = in.opacities[i];
    if (!(opacity * T(255) > T(1))) return;  // can never reach the 1/255 skip threshold
    auto tile = [](T pixel, int tiles) {
      return std::clamp(static_cast<int>(std::floor(pixel / T(kTileSize))), 0, tiles);
    };
    const int tx0 = tile(p.meanX - p.radius, tilesX16), tx1 = tile(p.meanX + p.radius + T(kTileSize), tilesX16);
    const int ty0 = tile(p.meanY - p.radius, tilesY16), ty1 = tile(p.meanY + p.radius + T(kTileSize), tilesY16);
    if (tx0 >= tx1 || ty0 >= ty1) return;
    // The ellipse's bounding box at alpha = 1/255, inside the reference's tiles and the image.
    const T level = 2 * std::log(opacity * T(255));
    const T ex = std::sqrt(level * p.a), ey = std::sqrt(level * p.c);
    const T x0 = std::max({p.meanX - ex, T(tx0 * kTileSize), T(0)});
    const T x1 = std::min({p.meanX + ex, T(tx1 * kTileSize), T(W)});
    const T y0 = std::max({p.meanY - ey, T(ty0 * kTileSize), T(0)});
    const T y1 = std::min({p.meanY + ey, T(ty1 * kTileSize), T(H)});
    if (!(x0 < x1 && y0 < y1)) return;
    // Pixels whose centres lie in the box (widened a hair: the exact test comes later).
    const T slack = T(1e-3);
    o.pixelX0 = static_cast<int>(std::ceil(x0 - T(0.5) - slack));
    o.pixelX1 = static_cast<int>(std::floor(x1 - T(0.5) + slack)) + 1;
    o.pixelY0 = static_cast<int>(std::ceil(y0 - T(0.5) - slack));
    o.pixelY1 = static_cast<int>(std::floor(y1 - T(0.5) + slack)) + 1;
    o.binX0 = static_cast<int>(std::floor(x0 / T(kBin)));
    o.binX1 = std::min(tilesX_, static_cast<int>(std::floor(x1 / T(kBin))) + 1);
    o.binY0 = static_cast<int>(std::floor(y0 / T(kBin)));
    o.binY1 = std::min(tilesY_, static_cast<int>(std::floor(y1 / T(kBin))) + 1);
    o.powerMin = -T(0.5) * level;
    o.x = p.meanX;
    o.y = p.meanY;
    o.conicA = p.c / p.det;
    o.conicB = -p.b / p.det;
    o.conicC = p.a / p.det;
    o.opacity = opacity;
    o.depth = p.v.z();
    for (int c = 0; c < 3; ++c) o.color[c] = p.color[c];
    visible_[i] = 1;
  });

  // One depth-sorted list per bin (ties in index order, as the reference's stable sort).
  const size_t tiles = static_cast<size_t>(tilesX_) * tilesY_;
  offsets_.assign(tiles + 1, 0);
  for (const Projected& p : projected_)
    for (int ty = p.binY0; ty < p.binY1; ++ty)
      for (int tx = p.binX0; tx < p.binX1; ++tx) ++offsets_[ty * tilesX_ + tx + 1];
  std::partial_sum(offsets_.begin(), offsets_.end(), offsets_.begin());
  lists_.resize(offsets_.back());
  {
    // Filled in global depth order (stable, so ties stay in index order), each bin's list is
    // already sorted the way the reference sorts it.
    std::vector<uint32_t> order, keys;
    order.reserve(n);
    keys.reserve(n);
    for (size_t i = 0; i < n; ++i)
      if (visible_[i]) {
        order.push_back(static_cast<uint32_t>(i));
        keys.push_back(depthKey(projected_[i].depth));
      }
    stableSortByKey(order, keys);
    std::vector<uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
    for (uint32_t i : order) {
      const Projected& p = projected_[i];
      for (int ty = p.binY0; ty < p.binY1; ++ty)
        for (int tx = p.binX0; tx < p.binX1; ++tx) lists_[fill[ty * tilesX_ + tx]++] = i;
    }
  }

  color_.assign(3 * static_cast<size_t>(W) * H, T(0));
  alpha_.assign(static_cast<size_t>(W) * H, T(0));
  contributors_.assign(static_cast<size_t>(W) * H, 0);
  // Per bin, Gaussians outside and the bin's pixels inside: each splat is read once per bin,
  // and every pixel still runs the reference's front-to-back loop in the same order.
  const Kernels<T, Projected> kernel = kernels<T, Projected>(wide_);
  parallel(tiles, 1, [&](size_t t, int) {
    kernel.forward(binRect(t), projected_.data(), lists_.data(), offsets_[t], offsets_[t + 1], bg_, color_.data(),
                   alpha_.data(), contributors_.data());
  });
  return color_;
}

template <typename T>
const SplatGradients<T>& DifferentiableRasterizer<T>::backward(const std::vector<T>& dColor) {
  const int threads = threadCount(threads_);
  const size_t n = in_.count;
  const size_t tiles = static_cast<size_t>(tilesX_) * tilesY_;

  // Step 1, per pixel back to front: gradients of the 2D splat parameters, summed per worker.
  constexpr int kG = kSplatGrads;
  partial_.resize(threads);
  for (std::vector<T>& p : partial_) p.assign(kG * n, T(0));
  std::vector<std::vector<T>>& partial = partial_;
  const Kernels<T, Projected> kernel = kernels<T, Projected>(wide_);
  parallel(tiles, 1, [&](size_t t, int w) {
    kernel.backward(binRect(t), projected_.data(), lists_.data(), offsets_[t], alpha_.data(), contributors_.data(),
                    dColor.data(), bg_, partial[w].data());
  });
  for (int w = 1; w < threads; ++w)
    for (size_t j = 0; j < kG * n; ++j) partial[0][j] += partial[w][j];
  const std::vector<T>& g2 = partial[0];

  // Step 2, per Gaussian: through conic, 2D covariance, Jacobian, 3D covariance, scales,
  // rotation, view transform and SH to the parameters.
  SplatGradients<T>& out = grads_;
  const int K = shCoefficients(in_.shDegree);
  out.means.assign(3 * n, T(0));
  out.scales.assign(3 * n, T(0));
  out.rotations.assign(4 * n, T(0));
  out.opacities.assign(n, T(0));
  out.sh.assign(3 * K * n, T(0));
  out.means2D.assign(2 * n, T(0));
  const M3<T> Rc = cam_.R.cast<T>();
  const T fx = T(cam_.fx), fy = T(cam_.fy);
  parallel(n, 1024, [&](size_t i, int) {
    if (!visible_[i]) return;
    const T* g = &g2[kG * i];
    const Projection<T> p = project(in_, i, cam_, lowPass_);
    out.opacities[i] = g[3];
    out.means2D[2 * i] = g[4];
    out.means2D[2 * i + 1] = g[5];

    // SH colour and its view direction.
    V3<T> dBasis[16];
    T basis[16];
    shBasis<T>(in_.shDegree, p.dir, basis, dBasis);
    V3<T> dDir = V3<T>::Zero();
    const T* sh = &in_.sh[3 * K * i];
    for (int ch = 0; ch < 3; ++ch) {
      if (p.colorClamped[ch]) continue;
      for (int k = 0; k < K; ++k) {
        out.sh[3 * K * i + 3 * k + ch] = basis[k] * g[ch];
        dDir += dBasis[k] * (sh[3 * k + ch] * g[ch]);
      }
    }
    V3<T> dX = (dDir - p.dir * p.dir.dot(dDir)) / p.dist;

    // Conic = inverse of the 2D covariance S: dL/dS = -S^-1 dL/dConic S^-1.
    M2<T> conic;
    conic << p.c / p.det, -p.b / p.det, -p.b / p.det, p.a / p.det;
    M2<T> dConic;
    dConic << g[6], T(0.5) * g[7], T(0.5) * g[7], g[8];
    const M2<T> dCov = -conic * dConic * conic;  // also dL/d(T Sigma T^T): the low-pass is a constant
    const M3<T> dSigma = p.Tm.transpose() * dCov * p.Tm;
    const M23<T> dTm = 2 * dCov * p.Tm * p.sigma;
    const M23<T> dJ = dTm * Rc.transpose();

    // Jacobian and mean position, both functions of the view-space point v.
    const T vz = p.v.z(), vz2 = vz * vz, vz3 = vz2 * vz;
    const T tx = p.J(0, 2) * -vz2 / fx, ty = p.J(1, 2) * -vz2 / fy;  // the clamped x, y
    V3<T> dV = V3<T>::Zero();
    dV.z() += dJ(0, 0) * -fx / vz2 + dJ(1, 1) * -fy / vz2;
    if (p.clampX) {
      dV.z() += dJ(0, 2) * fx * tx / vz3;
    } else {
      dV.x() += dJ(0, 2) * -fx / vz2;
      dV.z() += dJ(0, 2) * 2 * fx * tx / vz3;
    }
    if (p.clampY) {
      dV.z() += dJ(1, 2) * fy * ty / vz3;
    } else {
      dV.y() += dJ(1, 2) * -fy / vz2;
      dV.z() += dJ(1, 2) * 2 * fy * ty / vz3;
    }
    dV.x() += g[4] * fx / vz;
    dV.y() += g[5] * fy / vz;
    dV.z() += g[4] * -fx * p.v.x() / vz2 + g[5] * -fy * p.v.y() / vz2;
    dX += Rc.transpose() * dV;
    for (int c = 0; c < 3; ++c) out.means[3 * i + c] = dX[c];

    // Sigma = M M^T, M = R diag(s).
    const M3<T> dM = 2 * dSigma * p.M;
    M3<T> dR;
    for (int col = 0; col < 3; ++col) {
      out.scales[3 * i + col] = p.R.col(col).dot(dM.col(col));
      dR.col(col) = dM.col(col) * p.s[col];
    }
    const T r = p.q[0], x = p.q[1], y = p.q[2], z = p.q[3];
    Eigen::Matrix<T, 4, 1> dq;
    dq[0] = 2 * (z * (dR(1, 0) - dR(0, 1)) + y * (dR(0, 2) - dR(2, 0)) + x * (dR(2, 1) - dR(1, 2)));
    dq[1] = 2 * (y * (dR(1, 0) + dR(0, 1)) + z * (dR(2, 0) + dR(0, 2)) + r * (dR(2, 1) - dR(1, 2))) -
            4 * x * (dR(1, 1) + dR(2, 2));
    dq[2] = 2 * (x * (dR(1, 0) + dR(0, 1)) + r * (dR(0, 2) - dR(2, 0)) + z * (dR(2, 1) + dR(1, 2))) -
            4 * y * (dR(0, 0) + dR(2, 2));
    dq[3] = 2 * (r * (dR(1, 0) - dR(0, 1)) + x * (dR(2, 0) + dR(0, 2)) + y * (dR(2, 1) + dR(1, 2))) -
            4 * z * (dR(0, 0) + dR(1, 1));
    const Eigen::Matrix<T, 4, 1> dRaw = (dq - p.q * p.q.dot(dq)) / p.qNorm;  // through normalisation
    for (int c = 0; c < 4; ++c) out.rotations[4 * i + c] = dRaw[c];
  });
  return out;
}

template class DifferentiableRasterizer<float>;
template class DifferentiableRasterizer<double>;

}  // namespace mhg::splat
