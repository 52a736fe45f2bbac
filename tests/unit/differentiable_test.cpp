// The differentiable rasterizer: its forward is the reference's, and its analytic gradients
// match central finite differences in double precision on small random scenes.
#include "mhg/splat/differentiable.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mhg/imaging/orbit.h"
#include "mhg/imaging/png.h"
#include "mhg/splat/rasterizer.h"
#include "mhg/synth/scenes.h"

using namespace mhg;
using namespace mhg::splat;

namespace {

template <typename T>
struct Params {
  int degree = 0;
  std::vector<T> means, scales, rotations, opacities, sh;
  size_t size() const { return opacities.size(); }
  SplatInputs<T> inputs() const {
    return {size(), degree, means.data(), scales.data(), rotations.data(), opacities.data(), sh.data()};
  }
};

// Gaussians in a box in front of the camera, with moderate opacities (no 0.99 clamp).
Params<double> randomScene(int n, int degree, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), scale(0.06, 0.25), op(0.2, 0.8);
  Params<double> p;
  p.degree = degree;
  const int K = shCoefficients(degree);
  for (int i = 0; i < n; ++i) {
    p.means.insert(p.means.end(), {0.5 * u(rng), 0.4 * u(rng), 0.5 * u(rng)});
    p.scales.insert(p.scales.end(), {scale(rng), scale(rng), scale(rng)});
    p.rotations.insert(p.rotations.end(), {1 + u(rng), u(rng), u(rng), u(rng)});
    p.opacities.push_back(op(rng));
    for (int k = 0; k < K; ++k)
      for (int c = 0; c < 3; ++c) p.sh.push_back(k == 0 ? 0.8 * u(rng) : 0.3 * u(rng));
  }
  return p;
}

Camera smallCamera(int w = 32, int h = 24) {
  return Camera::lookAt(Vec3(0.3, -3.0, 0.4), Vec3::Zero(), Vec3::UnitZ(), 0.9, w, h);
}

double loss(const std::vector<double>& image, const std::vector<double>& weights) {
  double l = 0;
  for (size_t i = 0; i < image.size(); ++i) l += image[i] * weights[i];
  return l;
}

// dL/d(colour) of a loss that weighs every colour value at random in [-1, 1].
template <typename T>
std::vector<T> randomWeights(const Camera& cam, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<T> u(-1, 1);
  std::vector<T> weights(3 * cam.width * cam.height);
  for (T& w : weights) w = u(rng);
  return weights;
}

// A cloud's activated parameters, as the rasterizer takes them.
Params<float> paramsOf(const GaussianCloud& cloud) {
  Params<float> p;
  p.degree = cloud.shDegree;
  const int K = shCoefficients(p.degree), rest = cloud.restPerGaussian();
  p.means = cloud.positions;
  p.rotations = cloud.rotations;
  for (float v : cloud.scales) p.scales.push_back(std::exp(v));
  for (float v : cloud.opacity) p.opacities.push_back(1.0f / (1.0f + std::exp(-v)));
  for (size_t i = 0; i < cloud.size(); ++i)
    for (int k = 0; k < K; ++k)
      for (int c = 0; c < 3; ++c)
        p.sh.push_back(k == 0 ? cloud.fDc[3 * i + c] : cloud.fRest[rest * i + c * (K - 1) + k - 1]);
  return p;
}

// Rasterizers on the widest instruction set the CPU has, and on the portable baseline.
template <typename T>
struct BothPaths {
  DifferentiableRasterizer<T> wide{2};
  DifferentiableRasterizer<T> portable = [] {
    setenv("MHG_SIMD", "portable", 1);
    DifferentiableRasterizer<T> r(2);
    unsetenv("MHG_SIMD");
    return r;
  }();
};

synth::SynthScene robotArm() {
  synth::SynthOptions o;
  o.gaussians = 20000;
  return synth::makeScene("robot_arm", o);
}

}  // namespace

TEST(DifferentiableRasterizer, ForwardIsTheReference) {
  const synth::SynthScene s = robotArm();
  const Camera cam = OrbitView::framing(s.boundsMin, s.boundsMax, 0.8, 160, 120).camera(160, 120);
  const Params<float> p = paramsOf(s.cloud);
  std::vector<Image> refs;
  for (float lowPass : {kLowPass, 0.1f}) {
    RenderOptions ro;
    ro.background = Vec3f(0.2f, 0.3f, 0.4f);
    ro.lowPass = lowPass;
    refs.push_back(render(s.cloud, cam, ro));
    const Image& ref = refs.back();

    DifferentiableRasterizer<float> r;
    const float bg[3] = {0.2f, 0.3f, 0.4f};
    Image mine;
    mine.width = 160;
    mine.height = 120;
    mine.color = r.forward(p.inputs(), cam, bg, lowPass);
    EXPECT_GT(psnr(mine, ref), 60.0) << "low-pass " << lowPass;
    for (size_t i = 0; i < ref.alpha.size(); i += 37) EXPECT_NEAR(r.alpha()[i], ref.alpha[i], 1e-3);
  }
  EXPECT_LT(psnr(refs[0], refs[1]), 50.0) << "the low-pass should change the image";
}

TEST(DifferentiableRasterizer, GradientsMatchFiniteDifferences) {
  for (int degree : {0, 1, 3}) {
    Params<double> p = randomScene(8, degree, 11 + degree);
    const double lowPass = degree == 1 ? 0.1 : kLowPass;
    const Camera cam = smallCamera();
    const double bg[3] = {0.3, 0.1, 0.6};
    const std::vector<double> weights = randomWeights<double>(cam, 5);

    BothPaths<double> paths;
    for (DifferentiableRasterizer<double>* r : {&paths.wide, &paths.portable}) {
      r->forward(p.inputs(), cam, bg, lowPass);
      const SplatGradients<double> g = r->backward(weights);
      auto fd = [&](std::vector<double>& v, size_t k) {
        const double h = 1e-7, keep = v[k];
        v[k] = keep + h;
        const double up = loss(r->forward(p.inputs(), cam, bg, lowPass), weights);
        v[k] = keep - h;
        const double down = loss(r->forward(p.inputs(), cam, bg, lowPass), weights);
        v[k] = keep;
        return (up - down) / (2 * h);
      };
      int checked = 0, nonzero = 0;
      auto check = [&](std::vector<double>& values, const std::vector<double>& analytic, const char* what) {
        for (size_t k = 0; k < values.size(); ++k) {
          const double numeric = fd(values, k);
          EXPECT_NEAR(analytic[k], numeric, 1e-5 + 2e-4 * std::abs(numeric))
              << what << "[" << k << "], SH degree " << degree << ", low-pass " << lowPass << ", "
              << r->instructionSet();
          ++checked;
          nonzero += std::abs(numeric) > 1e-3;
        }
      };
      check(p.means, g.means, "means");
      check(p.scales, g.scales, "scales");
      check(p.rotations, g.rotations, "rotations");
      check(p.opacities, g.opacities, "opacities");
      check(p.sh, g.sh, "sh");
      EXPECT_GT(nonzero, checked / 2) << "the scene should be in view";
    }
  }
}

TEST(DifferentiableRasterizer, InstructionSetsAgree) {
  BothPaths<float> paths;
  if (std::string(paths.wide.instructionSet()) == paths.portable.instructionSet())
    GTEST_SKIP() << "this CPU has only the portable path";
  EXPECT_STREQ(paths.portable.instructionSet(), "portable");
  const synth::SynthScene s = robotArm();
  const Camera cam = OrbitView::framing(s.boundsMin, s.boundsMax, 0.8, 160, 120).camera(160, 120);
  const Params<float> p = paramsOf(s.cloud);
  const float bg[3] = {0.2f, 0.3f, 0.4f};
  const std::vector<float> weights = randomWeights<float>(cam, 3);
  Image a, b;
  a.width = b.width = cam.width;
  a.height = b.height = cam.height;
  a.color = paths.wide.forward(p.inputs(), cam, bg);
  b.color = paths.portable.forward(p.inputs(), cam, bg);
  EXPECT_GT(psnr(a, b), 70.0);
  const SplatGradients<float>& ga = paths.wide.backward(weights);
  const SplatGradients<float>& gb = paths.portable.backward(weights);
  auto close = [](const std::vector<float>& x, const std::vector<float>& y, const char* what) {
    ASSERT_EQ(x.size(), y.size());
    double scale = 0, diff = 0;
    for (size_t k = 0; k < x.size(); ++k) {
      scale = std::max(scale, std::abs(double(y[k])));
      diff = std::max(diff, std::abs(double(x[k]) - y[k]));
    }
    EXPECT_GT(scale, 0) << what;
    EXPECT_LT(diff, 1e-3 * scale) << what;
  };
  close(ga.means, gb.means, "means");
  close(ga.scales, gb.scales, "scales");
  close(ga.rotations, gb.rotations, "rotations");
  close(ga.opacities, gb.opacities, "opacities");
  close(ga.sh, gb.sh, "sh");
  close(ga.means2D, gb.means2D, "means2D");
}

TEST(DifferentiableRasterizer, ScreenSpaceGradientIsTheMeanPixelGradient) {
  // Shifting the principal point moves every mean by the same pixels and nothing else, so
  // dL/dcx is the sum of the screen-space x gradients (and likewise for y).
  Params<double> p = randomScene(10, 2, 3);
  Camera cam = smallCamera();
  const double bg[3] = {0, 0, 0};
  const std::vector<double> weights = randomWeights<double>(cam, 9);
  DifferentiableRasterizer<double> r;
  r.forward(p.inputs(), cam, bg);
  const SplatGradients<double> g = r.backward(weights);
  double sumX = 0, sumY = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    sumX += g.means2D[2 * i];
    sumY += g.means2D[2 * i + 1];
  }
  auto shifted = [&](double dx, double dy) {
    Camera c = cam;
    c.cx += dx;
    c.cy += dy;
    DifferentiableRasterizer<double> probe;
    return loss(probe.forward(p.inputs(), c, bg), weights);
  };
  const double h = 1e-6;
  EXPECT_NEAR(sumX, (shifted(h, 0) - shifted(-h, 0)) / (2 * h), 1e-4 * (1 + std::abs(sumX)));
  EXPECT_NEAR(sumY, (shifted(0, h) - shifted(0, -h)) / (2 * h), 1e-4 * (1 + std::abs(sumY)));
  EXPECT_GT(std::abs(sumX) + std::abs(sumY), 1e-3);
}

TEST(DifferentiableRasterizer, ThreadsDoNotChangeTheResult) {
  Params<double> p = randomScene(200, 3, 21);
  const Camera cam = smallCamera(64, 48);
  const double bg[3] = {0.5, 0.5, 0.5};
  std::vector<double> weights(3 * 64 * 48, 1.0);
  DifferentiableRasterizer<double> one(1), two(2);
  EXPECT_EQ(one.forward(p.inputs(), cam, bg), two.forward(p.inputs(), cam, bg));
  const SplatGradients<double> a = one.backward(weights), b = two.backward(weights);
  for (size_t k = 0; k < a.means.size(); ++k) EXPECT_NEAR(a.means[k], b.means[k], 1e-9 * (1 + std::abs(a.means[k])));
  for (size_t k = 0; k < a.sh.size(); ++k) EXPECT_NEAR(a.sh[k], b.sh[k], 1e-9 * (1 + std::abs(a.sh[k])));
}
