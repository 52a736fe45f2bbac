// The fused deformation network (server/train/src/fused_deform_net.h) against its LibTorch
// definition: equal outputs and equal weight gradients, on both instruction sets' kernels, for
// the profiles' shapes and shapes that need padding.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdlib>

#include "mhg/train/deform_model.h"

using namespace mhg;

namespace {

// The largest difference relative to the reference's largest magnitude.
double relativeError(const torch::Tensor& got, const torch::Tensor& want) {
  return (got - want).abs().max().item<double>() / std::max(1e-12, want.abs().max().item<double>());
}

struct Run {
  std::vector<torch::Tensor> outputs, grads;
};

// Outputs and weight gradients of a loss that weighs each output by a fixed random factor.
Run run(train::DeformNet& net, const torch::Tensor& x, double t, bool fused) {
  for (auto& p : net->parameters()) p.mutable_grad() = torch::Tensor();
  auto [dx, dq, ds] = fused ? net->forward(x, t) : net->forwardReference(x, t);
  torch::manual_seed(7);
  const torch::Tensor loss =
      (dx * torch::randn_like(dx)).sum() + (dq * torch::randn_like(dq)).sum() + (ds * torch::randn_like(ds)).sum();
  loss.backward();
  Run r{{dx.detach(), dq.detach(), ds.detach()}, {}};
  for (auto& p : net->parameters()) r.grads.push_back(p.grad().clone());
  return r;
}

void expectSame(const train::DeformNetConfig& c, int64_t n, const char* simd) {
  SCOPED_TRACE(testing::Message() << c.layers << "x" << c.width << " bands " << c.positionBands << "/" << c.timeBands
                                  << ", " << n << " points, " << simd);
  if (std::string(simd) == "portable")
    setenv("MHG_SIMD", "portable", 1);
  else
    unsetenv("MHG_SIMD");
  torch::manual_seed(3);
  train::DeformNet net(c);
  {  // weights of the size training reaches, not the heads' near-zero start
    torch::NoGradGuard guard;
    for (auto& p : net->parameters()) p.copy_(torch::randn_like(p) * 0.3);
  }
  const torch::Tensor x = (torch::rand({n, 3}) - 0.5) * 3;
  const Run fused = run(net, x, 0.37, true), reference = run(net, x, 0.37, false);
  for (size_t i = 0; i < 3; ++i)
    EXPECT_LT(relativeError(fused.outputs[i], reference.outputs[i]), 2e-5) << "output " << i;
  ASSERT_EQ(fused.grads.size(), reference.grads.size());
  for (size_t i = 0; i < fused.grads.size(); ++i)
    EXPECT_LT(relativeError(fused.grads[i], reference.grads[i]), 2e-5) << "parameter " << i;
  unsetenv("MHG_SIMD");
}

}  // namespace

TEST(FusedDeformNet, EqualsTheLibTorchNetworkInValueAndGradient) {
  for (const char* simd : {"native", "portable"}) {
    expectSame({4, 64, 6, 6}, 1000, simd);  // the fast profile
    expectSame({4, 64, 6, 6}, 1, simd);     // one point: a padded block
    expectSame({4, 64, 6, 4}, 1000, simd);  // the fast profile before (models trained with it)
    expectSame({3, 24, 2, 1}, 137, simd);   // padded width and encoding, the skip on the last layer
    expectSame({2, 16, 0, 0}, 65, simd);    // no skip connection, no encodings but the values
  }
  expectSame({8, 96, 10, 6}, 300, "native");  // the paper's shape, narrower
}

TEST(FusedDeformNet, PositionsThatNeedAGradientTakeTheReferencePath) {
  train::DeformNet net(train::DeformNetConfig{4, 32, 3, 2});
  const torch::Tensor x = torch::rand({20, 3}).requires_grad_(true);
  auto [dx, dq, ds] = net->forward(x, 0.5);
  (dx.sum() + dq.sum() + ds.sum()).backward();
  ASSERT_TRUE(x.grad().defined());
  EXPECT_GT(x.grad().abs().sum().item<double>(), 0);
  const torch::Tensor xd = torch::rand({20, 3}, torch::kFloat64);
  net->to(torch::kFloat64);
  auto [dxd, dqd, dsd] = net->forward(xd, 0.5);
  EXPECT_EQ(dxd.scalar_type(), torch::kFloat64);
}

// timeJerk is its formula: the offsets' second difference in time, one step either side of t
// (kept inside [0, 1]); it trains the network, and a network that ignores time has none.
TEST(DeformTimeJerk, IsTheOffsetsSecondDifferenceInTime) {
  torch::manual_seed(5);
  train::DeformNet net(train::DeformNetConfig{4, 32, 3, 2});
  {
    torch::NoGradGuard guard;
    for (auto& p : net->parameters()) p.copy_(torch::randn_like(p) * 0.3);
  }
  const torch::Tensor x = torch::rand({50, 3}) - 0.5;
  const double step = 0.05, scale = 2.0;
  for (const double t : {0.5, 0.01, 0.99}) {
    SCOPED_TRACE(testing::Message() << "t " << t);
    const double c = std::clamp(t, step, 1 - step);
    torch::NoGradGuard guard;
    auto [x0, q0, s0] = net->forwardReference(x, c - step);
    auto [x1, q1, s1] = net->forwardReference(x, c);
    auto [x2, q2, s2] = net->forwardReference(x, c + step);
    const double want = ((x0 - 2 * x1 + x2) / scale).pow(2).sum(1).mean().item<double>() +
                        (q0 - 2 * q1 + q2).pow(2).sum(1).mean().item<double>();
    const double got = train::timeJerk(net, x, t, step, scale).item<double>();
    EXPECT_GT(want, 0);
    EXPECT_NEAR(got, want, 1e-3 * want);  // the fused kernels against the reference, differenced
  }
  const torch::Tensor jerk = train::timeJerk(net, x, 0.5, step, scale);
  jerk.backward();
  double gradient = 0;
  for (auto& p : net->parameters())
    if (p.grad().defined()) gradient += p.grad().abs().sum().item<double>();
  EXPECT_GT(gradient, 0);

  train::DeformNet still(train::DeformNetConfig{2, 16, 2, 0});  // no time bands, but the time value itself
  {
    torch::NoGradGuard guard;
    for (auto& p : still->parameters()) p.copy_(torch::randn_like(p) * 0.3);
    // The input's last column is t: with its weights zero the network cannot see time.
    auto first = still->parameters()[0];
    first.select(1, first.size(1) - 1).zero_();
  }
  EXPECT_NEAR(train::timeJerk(still, x, 0.5, step, scale).item<double>(), 0, 1e-10);
}
