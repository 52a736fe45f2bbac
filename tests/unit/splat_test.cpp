// The CPU reference rasterizer against hand-computed pixels, SH against its definition.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "mhg/splat/rasterizer.h"
#include "mhg/splat/sh.h"
#include "mhg/synth/scenes.h"

using namespace mhg;
using namespace mhg::splat;

namespace {

// Camera axes equal world axes; the camera sits at z = -5 looking at +z with fx = fy = 64.
Camera frontCamera(int size = 64) {
  return Camera::lookAt(Vec3(0, 0, -5), Vec3::Zero(), Vec3(0, -1, 0), 2.0 * std::atan(0.5 * size / 64.0), size, size);
}

GaussianCloud oneGaussian(const Vec3f& x, float sigma, float opacity, const Vec3f& rgb, int node = 0) {
  GaussianCloud c;
  c.resize(1, 0);
  c.setPosition(0, x);
  c.setScale(0, Vec3f::Constant(sigma));
  c.setRotation(0, Quatf::Identity());
  c.opacity[0] = std::log(opacity / (1.0f - opacity));
  c.setBaseColor(0, rgb);
  c.nodeIds[0] = node;
  return c;
}

GaussianCloud merge(const GaussianCloud& a, const GaussianCloud& b) {
  GaussianCloud c = a;
  for (auto [dst, src] : {std::pair{&c.positions, &b.positions}, {&c.fDc, &b.fDc}, {&c.fRest, &b.fRest},
                          {&c.opacity, &b.opacity}, {&c.scales, &b.scales}, {&c.rotations, &b.rotations}})
    dst->insert(dst->end(), src->begin(), src->end());
  c.nodeIds.insert(c.nodeIds.end(), b.nodeIds.begin(), b.nodeIds.end());
  return c;
}

}  // namespace

TEST(Rasterizer, SingleGaussianMatchesHandComputedPixels) {
  const Vec3f rgb(1.0f, 0.5f, 0.25f), bg(0.1f, 0.2f, 0.3f);
  const GaussianCloud c = oneGaussian(Vec3f::Zero(), 0.1f, 0.5f, rgb);
  RenderOptions o;
  o.background = bg;
  o.depth = true;
  const Image img = render(c, frontCamera(), o);
  // Mean at pixel coordinates (32, 32); 2D variance (fx sigma / z)^2 + 0.3.
  const double var = std::pow(64.0 * 0.1 / 5.0, 2) + 0.3;
  for (auto [px, py] : {std::pair{32, 32}, {30, 33}, {34, 31}}) {
    const double dx = px + 0.5 - 32.0, dy = py + 0.5 - 32.0;
    const double alpha = 0.5 * std::exp(-0.5 * (dx * dx + dy * dy) / var);
    const Vec3f got = img.pixel(px, py);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], alpha * rgb[k] + (1 - alpha) * bg[k], 2e-6) << px << "," << py;
  }
  EXPECT_NEAR(img.depth[32 * 64 + 32], 5.0, 1e-5);
  // At (36, 29) alpha would be 0.5 exp(-0.5 * 26.5 / var) < 1/255: skipped, background exactly.
  EXPECT_LT(0.5 * std::exp(-0.5 * 26.5 / var), 1.0 / 255.0);
  EXPECT_EQ(img.pixel(36, 29), bg);
  EXPECT_EQ(img.pixel(2, 60), bg);
}

TEST(Rasterizer, AlphaIsClampedAt099) {
  // Place the mean on a pixel centre: x = 0.5 z / fx.
  const GaussianCloud c = oneGaussian(Vec3f(0.5f * 5 / 64, 0.5f * 5 / 64, 0), 0.1f, 0.99999f, Vec3f(1, 1, 1));
  const Image img = render(c, frontCamera(), RenderOptions());
  EXPECT_NEAR(img.pixel(32, 32).x(), 0.99, 1e-6);
  EXPECT_NEAR(img.alpha[32 * 64 + 32], 0.99, 1e-6);
}

TEST(Rasterizer, FaintGaussiansAreSkipped) {
  const GaussianCloud c = oneGaussian(Vec3f::Zero(), 0.1f, 0.003f, Vec3f(1, 1, 1));
  const Image img = render(c, frontCamera(), RenderOptions());
  for (float v : img.color) EXPECT_EQ(v, 0.0f);
}

TEST(Rasterizer, FrontToBackOrderAndEarlyStop) {
  const Vec3f red(1, 0, 0), blue(0, 0, 1);
  // The far one first in memory: sorting must still put the near one in front.
  // Both on the centre of pixel (32, 32): x = y = 0.5 depth / fx.
  const float f = 0.5f / 64.0f;
  const GaussianCloud c = merge(oneGaussian(Vec3f(7 * f, 7 * f, 2), 0.3f, 0.99999f, blue),
                                oneGaussian(Vec3f(5 * f, 5 * f, 0), 0.3f, 0.99999f, red));
  const Image img = render(c, frontCamera(), RenderOptions());
  const Vec3f p = img.pixel(32, 32);
  EXPECT_NEAR(p.x(), 0.99, 1e-6);
  EXPECT_LT(p.z(), 0.0100001);  // at most the 1% left after the front one
  // Near plane: a Gaussian behind the camera or closer than 0.2 is culled.
  const Image none = render(oneGaussian(Vec3f(0, 0, -4.9f), 0.3f, 0.9f, red), frontCamera(), RenderOptions());
  for (float v : none.color) EXPECT_EQ(v, 0.0f);
}

TEST(Rasterizer, NodeIdsAndDepth) {
  const GaussianCloud c = merge(oneGaussian(Vec3f(-1, 0, 0), 0.1f, 0.9f, Vec3f(1, 0, 0), 3),
                                oneGaussian(Vec3f(1, 0, 1), 0.1f, 0.9f, Vec3f(0, 1, 0), 5));
  RenderOptions o;
  o.nodeIds = o.depth = true;
  const Image img = render(c, frontCamera(), o);
  // x = -1 at z = 5 projects to 32 - 64/5; x = 1 at z = 6 to 32 + 64/6.
  EXPECT_EQ(img.nodeId[32 * 64 + 19], 3);
  EXPECT_EQ(img.nodeId[32 * 64 + 42], 5);
  EXPECT_EQ(img.nodeId[5 * 64 + 5], -1);
  EXPECT_NEAR(img.depth[32 * 64 + 42], 6.0, 1e-4);
}

TEST(Rasterizer, NodeTransformsEqualMovingTheCloud) {
  const synth::SynthScene s = synth::makeScene("robot_arm", {1, 4000, 1});
  std::vector<Rigid> transforms(s.tree.size());
  for (int n = 0; n < s.tree.size(); ++n)
    transforms[n] = {Quat(Eigen::AngleAxisd(0.1 * n, Vec3::UnitZ())), Vec3(0.02 * n, 0, 0)};
  GaussianCloud moved = s.cloud;
  for (size_t i = 0; i < moved.size(); ++i) {
    const Rigid& g = transforms[moved.nodeIds[i]];
    moved.setPosition(i, g.apply(moved.position(i).cast<double>()).cast<float>());
    const float* r = &moved.rotations[4 * i];
    moved.setRotation(i, (g.q * Quat(r[0], r[1], r[2], r[3]).normalized()).cast<float>());
  }
  const Camera cam = Camera::lookAt(Vec3(2.5, -2.5, 1.2), Vec3(0, 0, 0.5), Vec3(0, 0, 1), 0.8, 96, 96);
  const Image a = render(s.cloud, cam, RenderOptions(), &transforms);
  const Image b = render(moved, cam, RenderOptions());
  double worst = 0.0;
  for (size_t i = 0; i < a.color.size(); ++i) worst = std::max(worst, static_cast<double>(std::abs(a.color[i] - b.color[i])));
  EXPECT_LT(worst, 1e-3);
  // And the transforms really moved things.
  const Image still = render(s.cloud, cam, RenderOptions());
  double moveDiff = 0.0;
  for (size_t i = 0; i < a.color.size(); ++i) moveDiff += std::abs(a.color[i] - still.color[i]);
  EXPECT_GT(moveDiff, 10.0);
}

TEST(Rasterizer, ThreadCountDoesNotChangeTheImage) {
  const synth::SynthScene s = synth::makeScene("pendulum", {2, 5000, 3});
  const Camera cam = Camera::lookAt(Vec3(0, -3.5, 1.0), Vec3(-0.3, 0, 0.7), Vec3(0, 0, 1), 0.9, 80, 60);
  RenderOptions one, many;
  one.threads = 1;
  many.threads = 4;
  one.nodeIds = many.nodeIds = true;
  const Image a = render(s.cloud, cam, one), b = render(s.cloud, cam, many);
  EXPECT_EQ(a.color, b.color);
  EXPECT_EQ(a.nodeId, b.nodeId);
  std::set<int32_t> seen(a.nodeId.begin(), a.nodeId.end());
  for (int n = 0; n < s.tree.size(); ++n) EXPECT_TRUE(seen.count(n)) << "node " << n << " not drawn";
}

TEST(Camera, BlenderConvention) {
  // A D-NeRF camera at z = 4 looking down -Z (OpenGL axes), i.e. at the origin, Y up.
  Eigen::Matrix4d c2w = Eigen::Matrix4d::Identity();
  c2w(2, 3) = 4.0;
  const Camera cam = Camera::fromBlender(c2w, 0.6911, 100, 100);
  EXPECT_NEAR(cam.fx, 50.0 / std::tan(0.6911 / 2), 1e-9);
  const Vec3 o = cam.toCamera(Vec3::Zero());
  EXPECT_NEAR(o.z(), 4.0, 1e-12);
  EXPECT_NEAR(o.x(), 0.0, 1e-12);
  // World up appears above the centre (smaller pixel y); world +x to the right.
  EXPECT_LT(cam.toCamera(Vec3(0, 1, 0)).y(), 0.0);
  EXPECT_GT(cam.toCamera(Vec3(1, 0, 0)).x(), 0.0);
  EXPECT_LT((cam.position() - Vec3(0, 0, 4)).norm(), 1e-12);
}

TEST(SphericalHarmonics, HandValuesAlongZ) {
  float dc[3] = {0, 0, 0};
  float rest[45] = {};
  // Channel 0: the degree-1 z coefficient (index 2 -> rest 1); channel 1: degree-2 index 6;
  // channel 2: degree-3 index 12. Along +z their bases are C1, 2 C2[2], 2 C3[3].
  rest[0 * 15 + 1] = 0.1f;
  rest[1 * 15 + 5] = 0.1f;
  rest[2 * 15 + 11] = 0.1f;
  const Vec3f v = evalSH(3, dc, rest, Vec3f(0, 0, 1));
  EXPECT_NEAR(v.x(), 0.5 + 0.1 * 0.4886025119029199, 1e-6);
  EXPECT_NEAR(v.y(), 0.5 + 0.1 * 2 * 0.31539156525252005, 1e-6);
  EXPECT_NEAR(v.z(), 0.5 + 0.1 * 2 * 0.3731763325901154, 1e-6);
  const Vec3f d0 = evalSH(0, dc, nullptr, Vec3f(0, 0, 1));
  EXPECT_EQ(d0, Vec3f::Constant(0.5f));
}

TEST(SphericalHarmonics, BasisIsOrthonormalOnTheSphere) {
  // Y_i(d) read back through evalSH (offset to stay above the clamp), integrated over a
  // Fibonacci sphere: the 16 real SH basis functions must be orthonormal.
  const int n = 40000;
  std::vector<std::array<float, 16>> Y(n);
  for (int s = 0; s < n; ++s) {
    const double z = 1.0 - 2.0 * (s + 0.5) / n, r = std::sqrt(1.0 - z * z), phi = s * 2.399963229728653;
    const Vec3f d(static_cast<float>(r * std::cos(phi)), static_cast<float>(r * std::sin(phi)), static_cast<float>(z));
    for (int i = 0; i < 16; ++i) {
      float dc[3] = {0, 0, 0}, rest[45] = {};
      if (i == 0) dc[0] = 1.0f;
      else rest[i - 1] = 1.0f;
      dc[1] = 10.0f / 0.28209479177387814f;  // unused channel
      const float offset = 10.0f;
      dc[0] += offset / 0.28209479177387814f;
      Y[s][i] = evalSH(3, dc, rest, d).x() - 0.5f - offset;
    }
  }
  for (int i = 0; i < 16; ++i)
    for (int j = 0; j <= i; ++j) {
      double sum = 0.0;
      for (int s = 0; s < n; ++s) sum += static_cast<double>(Y[s][i]) * Y[s][j];
      EXPECT_NEAR(sum * 4.0 * 3.141592653589793 / n, i == j ? 1.0 : 0.0, 2e-3) << i << "," << j;
    }
}
