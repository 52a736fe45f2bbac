#pragma once
// The differentiable form of the reference rasterizer, for training: the same tile-based
// forward (EWA projection with the 1.3x frustum clamp and low-pass, SH up to degree 3,
// 16x16 tiles with depth-sorted lists, front-to-back compositing with the INRIA alpha clamp,
// skip and stop thresholds), keeping what the backward pass needs, and an analytic backward
// for means, scales, rotations, opacities and SH coefficients, plus the screen-space mean
// gradient densification uses. Free of LibTorch (server/train wraps it as an autograd
// function); templated on the scalar so gradients can be checked in double precision.
#include <cstdint>
#include <functional>
#include <vector>

#include "mhg/imaging/camera.h"
#include "mhg/splat/rasterizer.h"

namespace mhg::splat {

struct BinRect;

// The parameters being optimised, as flat arrays for `count` Gaussians.
template <typename T>
struct SplatInputs {
  size_t count = 0;
  int shDegree = 0;
  const T* means = nullptr;      // 3 per Gaussian, world space
  const T* scales = nullptr;     // 3 per Gaussian, linear (exp of the log scales)
  const T* rotations = nullptr;  // 4 per Gaussian, w x y z, normalised here
  const T* opacities = nullptr;  // 1 per Gaussian, in (0, 1) (sigmoid of the logits)
  const T* sh = nullptr;         // (degree+1)^2 * 3 per Gaussian, [coefficient][channel]
};

template <typename T>
struct SplatGradients {
  std::vector<T> means, scales, rotations, opacities, sh;
  std::vector<T> means2D;  // 2 per Gaussian: dL/d(pixel position of the mean)
};

// Runs body(worker) once for each worker in [0, workers), in parallel. The default makes
// std::threads; a trainer passes its framework's thread pool, so the two never compete for
// the same cores.
using WorkerPool = std::function<void(int workers, const std::function<void(int worker)>& body)>;

template <typename T>
class DifferentiableRasterizer {
 public:
  // Compositing runs on AVX2 + FMA where the CPU has them, else on the build's baseline
  // instruction set; MHG_SIMD=portable forces the latter (to compare the two).
  explicit DifferentiableRasterizer(int threads = 0, WorkerPool pool = {});
  const char* instructionSet() const { return wide_ ? "avx2" : "portable"; }

  // Renders 3 * width * height colour values (row-major RGB), composited over `background`,
  // with `lowPass` px^2 added to every projected covariance. Inputs must stay alive and
  // unchanged until backward().
  const std::vector<T>& forward(const SplatInputs<T>& inputs, const Camera& camera, const T background[3],
                                T lowPass = T(kLowPass));
  // From dL/d(colour) (same layout as forward's output) to the parameters' gradients (valid
  // until the next backward). Buffers are kept between calls: reuse one rasterizer.
  const SplatGradients<T>& backward(const std::vector<T>& colorGrad);

  // After forward: Gaussians that touched a tile (radius > 0), for densification statistics.
  const std::vector<uint8_t>& visible() const { return visible_; }
  const std::vector<T>& alpha() const { return alpha_; }

  // A Gaussian as the compositing sees it; binX/Y are bins of kBin pixels.
  struct Projected {
    T x = 0, y = 0, conicA = 0, conicB = 0, conicC = 0, opacity = 0, depth = 0;
    T powerMin = 0;  // alpha >= 1/255 exactly where the exponent is at least this
    T color[3] = {0, 0, 0};
    int binX0 = 0, binY0 = 0, binX1 = 0, binY1 = 0;
    int pixelX0 = 0, pixelY0 = 0, pixelX1 = 0, pixelY1 = 0;  // pixels it can reach, [x0, x1)
  };
  // The reference lists Gaussians per 16x16 tile and tests every pixel of a tile; here a
  // Gaussian is listed in the 8x8 bins where its 16x16 tiles and its alpha >= 1/255 ellipse
  // overlap, which tests far fewer pixels and composites exactly the same ones, in the same
  // depth order.
  static constexpr int kBin = 8;

 private:
  // fn(i, worker) for i in [0, n), handed out in chunks.
  template <class Fn>
  void parallel(size_t n, size_t chunk, Fn fn) const;

  BinRect binRect(size_t bin) const;

  int threads_;
  WorkerPool pool_;
  bool wide_ = false;
  SplatInputs<T> in_{};
  Camera cam_;
  T bg_[3] = {0, 0, 0};
  T lowPass_ = T(kLowPass);
  std::vector<Projected> projected_;
  std::vector<uint32_t> offsets_, lists_;
  std::vector<T> color_, alpha_;
  std::vector<uint32_t> contributors_;  // per pixel: list entries composited (end of the walk)
  std::vector<uint8_t> visible_;
  std::vector<std::vector<T>> partial_;  // per worker, backward's per-splat sums
  SplatGradients<T> grads_;
  int tilesX_ = 0, tilesY_ = 0;
};

extern template class DifferentiableRasterizer<float>;
extern template class DifferentiableRasterizer<double>;

}  // namespace mhg::splat
