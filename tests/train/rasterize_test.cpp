// The LibTorch binding of the differentiable rasterizer, the losses, and a tiny fit whose
// loss falls.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "../support/conv_ssim.h"
#include "mhg/splat/differentiable.h"
#include "mhg/imaging/orbit.h"
#include "mhg/splat/rasterizer.h"
#include "mhg/synth/scenes.h"
#include "mhg/train/losses.h"
#include "mhg/train/rasterize.h"

using namespace mhg;

namespace {

Camera camera(double azimuth, int w = 32, int h = 32) {
  return Camera::lookAt(Vec3(3 * std::cos(azimuth), 3 * std::sin(azimuth), 0.8), Vec3::Zero(), Vec3::UnitZ(), 0.8,
                               w, h);
}

train::GaussianTensors randomGaussians(int64_t n, int K, torch::Dtype dtype, unsigned seed) {
  torch::manual_seed(seed);
  auto o = torch::TensorOptions().dtype(dtype);
  train::GaussianTensors g;
  g.means = (torch::rand({n, 3}, o) - 0.5) * 1.2;
  g.scales = torch::rand({n, 3}, o) * 0.1 + 0.05;
  g.rotations = torch::randn({n, 4}, o);
  g.opacities = torch::rand({n, 1}, o) * 0.6 + 0.2;
  g.sh = torch::randn({n, K, 3}, o) * 0.3;
  return g;
}

void requireGrad(train::GaussianTensors& g) {
  for (torch::Tensor* t : {&g.means, &g.scales, &g.rotations, &g.opacities, &g.sh}) t->set_requires_grad(true);
}

}  // namespace

TEST(Rasterize, AutogradGivesTheCoreGradients) {
  train::GaussianTensors g = randomGaussians(20, 9, torch::kFloat64, 1);
  requireGrad(g);
  const Camera cam = camera(0.4);
  train::RenderAux aux;
  // A low-pass other than the default: it must reach the core.
  const torch::Tensor image = train::rasterize(g, cam, {Vec3f(0.1f, 0.2f, 0.3f), 0.15f}, &aux);
  ASSERT_EQ(image.sizes(), torch::IntArrayRef({32, 32, 3}));
  torch::manual_seed(3);
  const torch::Tensor w = torch::randn({32, 32, 3}, torch::kFloat64);
  (image * w).sum().backward();

  splat::DifferentiableRasterizer<double> core;
  const auto c = [](const torch::Tensor& t) { return t.contiguous(); };
  const torch::Tensor m = c(g.means.detach()), s = c(g.scales.detach()), r = c(g.rotations.detach()),
                      op = c(g.opacities.detach()), sh = c(g.sh.detach());
  splat::SplatInputs<double> in{20, 2, m.data_ptr<double>(), s.data_ptr<double>(), r.data_ptr<double>(),
                                op.data_ptr<double>(), sh.data_ptr<double>()};
  const double bg[3] = {0.1f, 0.2f, 0.3f};
  const std::vector<double>& ref = core.forward(in, cam, bg, double(0.15f));
  const torch::Tensor wc = w.contiguous();
  const splat::SplatGradients<double> grads = core.backward(std::vector<double>(wc.data_ptr<double>(), wc.data_ptr<double>() + wc.numel()));
  EXPECT_TRUE(torch::allclose(image.flatten(), torch::tensor(ref, torch::kFloat64)));
  EXPECT_TRUE(torch::allclose(g.means.grad().flatten(), torch::tensor(grads.means, torch::kFloat64)));
  EXPECT_TRUE(torch::allclose(g.sh.grad().flatten(), torch::tensor(grads.sh, torch::kFloat64)));
  EXPECT_TRUE(torch::allclose(g.rotations.grad().flatten(), torch::tensor(grads.rotations, torch::kFloat64)));
  ASSERT_TRUE(aux.means2D.grad().defined());
  EXPECT_TRUE(torch::allclose(aux.means2D.grad().flatten(), torch::tensor(grads.means2D, torch::kFloat64)));
  EXPECT_GT(aux.visible.sum().item<int64_t>(), 10);
  EXPECT_EQ(aux.alpha.sizes(), torch::IntArrayRef({32, 32}));
}

TEST(Rasterize, BadInputsAreRefused) {
  train::GaussianTensors g = randomGaussians(5, 4, torch::kFloat32, 2);
  g.scales = torch::ones({5, 2});
  EXPECT_THROW(train::rasterize(g, camera(0)), std::invalid_argument);
  g = randomGaussians(5, 5, torch::kFloat32, 2);
  EXPECT_THROW(train::rasterize(g, camera(0)), std::invalid_argument);
  g = randomGaussians(5, 4, torch::kFloat32, 2);
  g.opacities = g.opacities.to(torch::kFloat64);
  EXPECT_THROW(train::rasterize(g, camera(0)), std::invalid_argument);
  g = randomGaussians(5, 4, torch::kFloat32, 2);
  EXPECT_NO_THROW(train::rasterize(g, camera(0)));
  for (float lowPass : {-0.1f, std::nanf("")})
    EXPECT_THROW(train::rasterize(g, camera(0), {Vec3f::Zero(), lowPass}), std::invalid_argument) << lowPass;
}

TEST(Losses, SsimAndPsnr) {
  torch::manual_seed(4);
  const torch::Tensor a = torch::rand({24, 20, 3});
  EXPECT_NEAR(train::ssim(a, a).item<double>(), 1.0, 1e-5);
  EXPECT_LT(train::ssim(a, torch::rand({24, 20, 3})).item<double>(), 0.2);
  EXPECT_NEAR(train::psnr(a, (a + 0.1).clamp(0, 1)), 20.0, 1.0);
  const torch::Tensor x = a.clone().requires_grad_(true);
  train::photometricLoss(x, torch::zeros_like(a)).backward();
  EXPECT_GT(x.grad().abs().sum().item<double>(), 0.0);
}

TEST(Losses, SilhouetteBandSplitsTheError) {
  // A 4x4 white square on black in a 10x10 image: the band is the ring of pixels next to its
  // edge, inside and out (the 6x6 square around it minus the 2x2 core).
  torch::Tensor gt = torch::zeros({10, 10, 3});
  gt.slice(0, 3, 7).slice(1, 3, 7).fill_(1.0);
  const torch::Tensor band = train::silhouetteBand(gt, Vec3f::Zero());
  EXPECT_EQ(band.sum().item<int64_t>(), 36 - 4);
  EXPECT_TRUE(band[2][2].item<bool>());
  EXPECT_FALSE(band[4][4].item<bool>());
  EXPECT_FALSE(band[0][0].item<bool>());
  // Over a white background the object is what is not white.
  EXPECT_EQ(train::silhouetteBand(1.0 - gt, Vec3f::Ones()).sum().item<int64_t>(), 36 - 4);

  // An error only on the band: all of it is the band's, and off the band the render is exact.
  torch::Tensor pred = gt.clone();
  pred[2][5].fill_(0.5);
  train::EdgeSplit e = train::edgeSplit(pred, gt, band);
  EXPECT_DOUBLE_EQ(e.bandShare, 1.0);
  EXPECT_DOUBLE_EQ(e.psnrOffBand, 99.0);
  EXPECT_DOUBLE_EQ(e.bandPixels, 0.32);
  // An error off the band too: the split follows the squared errors.
  pred[0][0].fill_(0.5);
  e = train::edgeSplit(pred, gt, band);
  EXPECT_NEAR(e.bandShare, 0.5, 1e-9);
  EXPECT_NEAR(e.psnrOffBand, 10 * std::log10(3 * 68.0 / 0.75), 1e-6);  // 3 x 0.25 over 68 pixels x 3 channels
}

TEST(Losses, RecompositingOverANewBackgroundLeavesTheBandOut) {
  // The white square on black again, its core a dark grey, and a render that differs everywhere.
  torch::Tensor gt = torch::zeros({10, 10, 3});
  gt.slice(0, 3, 7).slice(1, 3, 7).fill_(1.0);
  gt.slice(0, 4, 6).slice(1, 4, 6).fill_(0.25);
  const train::BackgroundMasks m = train::backgroundMasks(gt, Vec3f::Zero());
  EXPECT_EQ(m.band.sum().item<int64_t>(), 32);
  EXPECT_EQ(m.background.sum().item<int64_t>(), 100 - 36);
  EXPECT_FALSE((m.band & m.background).any().item<bool>());
  const torch::Tensor render = torch::full({10, 10, 3}, 0.7).requires_grad_(true);
  const torch::Tensor t = train::recomposited(gt, m, Vec3f(0.1f, 0.5f, 0.9f), render);
  EXPECT_FLOAT_EQ(t[0][0][2].item<float>(), 0.9f);        // background: the new colour
  EXPECT_FLOAT_EQ(t[2][2][0].item<float>(), 0.7f);        // band: the render itself
  EXPECT_FLOAT_EQ(t[4][4][1].item<float>(), 0.25f);       // object: as it was
  EXPECT_FALSE(t.requires_grad());                         // the band adds no loss
  // A loss against it takes gradient off the band only.
  (render - t).abs().sum().backward();
  EXPECT_EQ(render.grad().abs().sum(-1).gt(0).sum().item<int64_t>(), 100 - 32);
}

TEST(Losses, FusedSsimIsTheConvolutionForm) {
  // Sizes above, near and below the 11x11 window, where the zero padding matters most.
  for (auto [h, w] : {std::pair<int64_t, int64_t>{37, 29}, {11, 12}, {4, 7}}) {
    torch::manual_seed(static_cast<uint64_t>(h));
    const torch::Tensor target = torch::rand({h, w, 3}, torch::kFloat64);
    const torch::Tensor base = (target + 0.2 * torch::randn({h, w, 3}, torch::kFloat64)).clamp(0, 1);
    const torch::Tensor x = base.clone().requires_grad_(true), ref = base.clone().requires_grad_(true);
    const torch::Tensor s = train::ssim(x, target), sr = test::convSsim(ref, target);
    EXPECT_NEAR(s.item<double>(), sr.item<double>(), 1e-12) << h << "x" << w;
    (3.0 * s).backward();
    (3.0 * sr).backward();
    EXPECT_TRUE(torch::allclose(x.grad(), ref.grad(), 1e-9, 1e-12)) << h << "x" << w << ": max difference "
                                                                     << (x.grad() - ref.grad()).abs().max().item<double>();
    EXPECT_GT(x.grad().abs().max().item<double>(), 1e-4);
  }
  // Float32 agrees with float64 to float precision.
  const torch::Tensor a = torch::rand({50, 60, 3}), b = torch::rand({50, 60, 3});
  EXPECT_NEAR(train::ssim(a, b).item<double>(), train::ssim(a.to(torch::kFloat64), b.to(torch::kFloat64)).item<double>(), 1e-5);
  EXPECT_THROW(train::ssim(a, torch::rand({50, 61, 3})), std::invalid_argument);
  EXPECT_THROW(train::ssim(a.to(torch::kInt32), b), std::invalid_argument);
}

TEST(Rasterize, TinyFitLossFalls) {
  // Targets: a built-in scene seen from four sides; the fit starts from random Gaussians.
  synth::SynthOptions so;
  so.gaussians = 1000;
  so.shDegree = 0;
  const synth::SynthScene scene = synth::makeScene("pendulum", so);
  std::vector<Camera> cams;
  std::vector<torch::Tensor> targets;
  const Vec3 centre = 0.5 * (scene.boundsMin + scene.boundsMax);
  for (int k = 0; k < 4; ++k) {
    OrbitView v = OrbitView::framing(scene.boundsMin, scene.boundsMax, 0.8, 40, 40, 1.57 * k, 0.3);
    cams.push_back(v.camera(40, 40));
    splat::RenderOptions ro;
    const Image img = splat::render(scene.cloud, cams.back(), ro);
    targets.push_back(torch::tensor(img.color).reshape({40, 40, 3}));
  }
  torch::manual_seed(5);
  const double extent = scene.extent();
  torch::Tensor means = (torch::rand({400, 3}) - 0.5) * (0.6 * extent) + torch::tensor({centre.x(), centre.y(), centre.z()}).to(torch::kFloat32);
  torch::Tensor logScales = torch::full({400, 3}, std::log(0.03 * extent));
  torch::Tensor rotations = torch::cat({torch::ones({400, 1}), torch::zeros({400, 3})}, 1);
  torch::Tensor logits = torch::full({400, 1}, -2.0);
  torch::Tensor sh = torch::zeros({400, 1, 3});
  std::vector<torch::Tensor> params{means, logScales, rotations, logits, sh};
  for (torch::Tensor& p : params) p.set_requires_grad(true);
  torch::optim::Adam adam({torch::optim::OptimizerParamGroup({params[0]}, std::make_unique<torch::optim::AdamOptions>(0.002 * extent)),
                           torch::optim::OptimizerParamGroup({params[1]}, std::make_unique<torch::optim::AdamOptions>(0.01)),
                           torch::optim::OptimizerParamGroup({params[2]}, std::make_unique<torch::optim::AdamOptions>(0.005)),
                           torch::optim::OptimizerParamGroup({params[3]}, std::make_unique<torch::optim::AdamOptions>(0.05)),
                           torch::optim::OptimizerParamGroup({params[4]}, std::make_unique<torch::optim::AdamOptions>(0.01))});
  auto step = [&](int k, bool learn) {
    train::GaussianTensors g{params[0], params[1].exp(), params[2], torch::sigmoid(params[3]), params[4]};
    const torch::Tensor image = train::rasterize(g, cams[k % 4]);
    const torch::Tensor loss = train::photometricLoss(image, targets[k % 4]);
    if (learn) {
      adam.zero_grad();
      loss.backward();
      adam.step();
    }
    return std::pair{loss.item<double>(), train::psnr(image.detach(), targets[k % 4])};
  };
  double before = 0, psnrBefore = 0, after = 0, psnrAfter = 0;
  for (int k = 0; k < 4; ++k) {
    auto [l, p] = step(k, false);
    before += l / 4;
    psnrBefore += p / 4;
  }
  for (int it = 0; it < 300; ++it) step(it, true);
  for (int k = 0; k < 4; ++k) {
    auto [l, p] = step(k, false);
    after += l / 4;
    psnrAfter += p / 4;
  }
  std::printf("loss %.4f -> %.4f, PSNR %.1f -> %.1f dB\n", before, after, psnrBefore, psnrAfter);
  EXPECT_LT(after, 0.5 * before);
  EXPECT_GT(psnrAfter, psnrBefore + 5.0);
}
