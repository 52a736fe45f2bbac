#include "mhg/splat/rasterizer.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "gaussian_math.h"
#include "mhg/math/parallel.h"
#include "mhg/splat/sh.h"

namespace mhg::splat {
namespace {

struct Projected {
  float x = 0, y = 0;  // pixel coordinates of the mean (pixel centres at i + 0.5)
  float conicA = 0, conicB = 0, conicC = 0;
  float opacity = 0;
  float depth = 0;
  Vec3f color;
  int tileX0 = 0, tileY0 = 0, tileX1 = 0, tileY1 = 0;  // [x0, x1) x [y0, y1), empty if culled
  int node = 0;
};

float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

// Step 1: EWA projection (the differentiable rasterizer's, in double), colour and tile footprint
// of one Gaussian.
Projected project(const GaussianCloud& cloud, size_t i, const Camera& cam, double lowPass,
                  const std::vector<Rigid>* transforms, int tilesX, int tilesY) {
  Projected p;
  Vec3 x = cloud.position(i).cast<double>();
  const float* r = &cloud.rotations[4 * i];
  Quat q = Quat(r[0], r[1], r[2], r[3]).normalized();
  p.node = cloud.nodeIds[i];
  if (transforms && p.node < static_cast<int>(transforms->size())) {
    const Rigid& g = (*transforms)[p.node];
    x = g.apply(x);
    q = g.q * q;
  }
  const Vec3 v = cam.toCamera(x);
  const Vec3 s(std::exp(cloud.scales[3 * i]), std::exp(cloud.scales[3 * i + 1]), std::exp(cloud.scales[3 * i + 2]));
  const detail::Ewa<double> e = detail::ewa(v, detail::V4<double>(q.w(), q.x(), q.y(), q.z()), s, cam, lowPass);
  if (!e.valid) return p;
  p.conicA = static_cast<float>(e.c / e.det);
  p.conicB = static_cast<float>(-e.b / e.det);
  p.conicC = static_cast<float>(e.a / e.det);
  const double radius = e.radius;
  p.x = static_cast<float>(e.meanX);
  p.y = static_cast<float>(e.meanY);
  p.depth = static_cast<float>(v.z());
  p.opacity = sigmoid(cloud.opacity[i]);

  // Tiles the 3-sigma square touches; pixel centres sit at (i + 0.5).
  auto tile = [](double pixel, int tiles) {
    return std::clamp(static_cast<int>(std::floor(pixel / kTileSize)), 0, tiles);
  };
  p.tileX0 = tile(p.x - radius, tilesX);
  p.tileX1 = tile(p.x + radius + kTileSize, tilesX);
  p.tileY0 = tile(p.y - radius, tilesY);
  p.tileY1 = tile(p.y + radius + kTileSize, tilesY);
  if (p.tileX0 >= p.tileX1 || p.tileY0 >= p.tileY1) return p;

  const Vec3f dir = (x - cam.position()).normalized().cast<float>();
  const int rest = cloud.restPerGaussian();
  p.color = evalSH(cloud.shDegree, &cloud.fDc[3 * i], rest ? &cloud.fRest[rest * i] : nullptr, dir);
  return p;
}

}  // namespace

Image render(const GaussianCloud& cloud, const Camera& cam, const RenderOptions& options,
             const std::vector<Rigid>* transforms) {
  const int threads = threadCount(options.threads);
  const int W = cam.width, H = cam.height;
  const int tilesX = (W + kTileSize - 1) / kTileSize, tilesY = (H + kTileSize - 1) / kTileSize;
  const size_t n = cloud.size();

  std::vector<Projected> projected(n);
  parallelFor(n, threads, 4096,
              [&](size_t i) { projected[i] = project(cloud, i, cam, options.lowPass, transforms, tilesX, tilesY); });

  // Step 2: one depth-sorted list per tile (counting pass, prefix sum, fill, sort).
  const size_t tiles = static_cast<size_t>(tilesX) * tilesY;
  std::vector<uint32_t> offsets(tiles + 1, 0);
  for (const Projected& p : projected)
    for (int ty = p.tileY0; ty < p.tileY1; ++ty)
      for (int tx = p.tileX0; tx < p.tileX1; ++tx) ++offsets[ty * tilesX + tx + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  std::vector<uint32_t> lists(offsets.back());
  {
    std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (size_t i = 0; i < n; ++i) {
      const Projected& p = projected[i];
      for (int ty = p.tileY0; ty < p.tileY1; ++ty)
        for (int tx = p.tileX0; tx < p.tileX1; ++tx) lists[fill[ty * tilesX + tx]++] = static_cast<uint32_t>(i);
    }
  }
  parallelFor(tiles, threads, 4, [&](size_t t) {
    std::stable_sort(lists.begin() + offsets[t], lists.begin() + offsets[t + 1],
                     [&](uint32_t a, uint32_t b) { return projected[a].depth < projected[b].depth; });
  });

  // Step 3: front-to-back compositing per pixel, tile by tile.
  Image image;
  image.width = W;
  image.height = H;
  image.color.assign(3 * static_cast<size_t>(W) * H, 0.0f);
  image.alpha.assign(static_cast<size_t>(W) * H, 0.0f);
  if (options.depth) image.depth.assign(static_cast<size_t>(W) * H, 0.0f);
  if (options.nodeIds) image.nodeId.assign(static_cast<size_t>(W) * H, -1);
  parallelFor(tiles, threads, 1, [&](size_t t) {
    const int tx = static_cast<int>(t % tilesX), ty = static_cast<int>(t / tilesX);
    for (int py = ty * kTileSize; py < std::min(H, (ty + 1) * kTileSize); ++py)
      for (int px = tx * kTileSize; px < std::min(W, (tx + 1) * kTileSize); ++px) {
        const float cx = px + 0.5f, cy = py + 0.5f;
        float T = 1.0f, depth = 0.0f, best = 0.0f;
        Vec3f C = Vec3f::Zero();
        int node = -1;
        for (uint32_t k = offsets[t]; k < offsets[t + 1]; ++k) {
          const Projected& p = projected[lists[k]];
          const float dx = p.x - cx, dy = p.y - cy;
          const float power = -0.5f * (p.conicA * dx * dx + p.conicC * dy * dy) - p.conicB * dx * dy;
          if (power > 0.0f) continue;
          const float alpha = std::min(kMaxAlpha, p.opacity * std::exp(power));
          if (alpha < kMinAlpha) continue;
          const float nextT = T * (1.0f - alpha);
          if (nextT < kMinTransmittance) break;
          const float w = alpha * T;
          C += w * p.color;
          depth += w * p.depth;
          if (w > best) {
            best = w;
            node = p.node;
          }
          T = nextT;
        }
        const size_t pix = static_cast<size_t>(py) * W + px;
        for (int c = 0; c < 3; ++c) image.color[3 * pix + c] = C[c] + T * options.background[c];
        image.alpha[pix] = 1.0f - T;
        if (options.depth) image.depth[pix] = T < 1.0f ? depth / (1.0f - T) : 0.0f;
        if (options.nodeIds) image.nodeId[pix] = node;
      }
  });
  return image;
}

}  // namespace mhg::splat
