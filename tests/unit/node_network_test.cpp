// The served node networks: the kernels (AVX2 + FMA and the portable copy) against Eigen's
// products, on the shapes serving meets, and the positional encoding against sin and cos of
// every band.
#include "mhg/hierarchy/node_network.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "../support/random_tree.h"
#include "mhg/hierarchy/motion_engine.h"

using namespace mhg;

namespace {

// Outputs of every node for random inputs: served kernels vs Eigen, largest relative gap.
double worstGap(const NetworkConfig& config, int nodes, unsigned seed) {
  const NetworkBank bank = NetworkBank::random(config, {}, nodes, seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> x(config.inputDim());
  double worst = 0.0;
  for (int n = 0; n < nodes; ++n) {
    for (float& v : x) v = u(rng);
    float a[NetworkConfig::kOutputDim], b[NetworkConfig::kOutputDim];
    bank.forward(n, x.data(), a);
    bank.forwardReference(n, x.data(), b);
    double scale = 1e-3;
    for (float v : b) scale = std::max(scale, double(std::abs(v)));
    for (int k = 0; k < NetworkConfig::kOutputDim; ++k) worst = std::max(worst, std::abs(a[k] - b[k]) / scale);
  }
  return worst;
}

}  // namespace

TEST(NodeNetworks, ServingKernelsEqualEigensProducts) {
  const std::vector<NetworkConfig> shapes = {
      {},               // the served default: 40 inputs, 4 x 64
      {10, 6, 256, 8},  // the paper's 8 x 256 with 10 and 6 bands
      {0, 0, 80, 2},    // a block of 64 and one of 16; 4 inputs
      {2, 1, 12, 1},    // narrower than a block
      {4, 6, 1, 3},     // one unit wide
  };
  for (const char* simd : {"native", "portable"}) {
    if (std::string(simd) == "portable") setenv("MHG_SIMD", "portable", 1);
    for (const NetworkConfig& c : shapes)
      EXPECT_LT(worstGap(c, 9, 5), 1e-5) << simd << ": " << c.width << " wide, " << c.hiddenLayers << " layers";
    unsetenv("MHG_SIMD");
  }
}

// A whole motion step on either instruction set: the same transforms, bit for bit (the
// kernels make the same sums in the same order, without fused multiply-adds).
TEST(NodeNetworks, AvxAndPortableStepsAgree) {
  for (int nodes : {64, 256}) {
    auto tree = std::make_shared<const MotionTree>(test::randomTree(nodes, 4));
    const MotionEngine engine(tree, test::randomBank(nodes, 6));
    ControlState state;
    state.nodes.resize(nodes);
    state.nodes[3].scaleRot = 0.5;  // an edit or two, as a served scene has
    state.nodes[5].warp.speed = 2.0;
    MotionFrame wide, narrow;
    engine.evaluate(0.3, state, &wide);
    setenv("MHG_SIMD", "portable", 1);
    engine.evaluate(0.3, state, &narrow);
    unsetenv("MHG_SIMD");
    for (int n = 0; n < nodes; ++n) {
      EXPECT_EQ(wide.nodes[n].global.q.coeffs(), narrow.nodes[n].global.q.coeffs()) << n;
      EXPECT_EQ(wide.nodes[n].global.t, narrow.nodes[n].global.t) << n;
    }
  }
}

TEST(NodeNetworks, TheEncodingIsEveryBandsSineAndCosine) {
  NetworkConfig config;
  config.positionBands = 16;
  config.timeBands = 16;
  const InputNormalization norm{Vec3(0.1, -0.2, 0.3), 1.7};
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<float> got(config.inputDim());
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 x(u(rng), u(rng), u(rng));
    const double tau = 0.5 * (u(rng) + 2.0);
    encodeInput(config, norm, x, tau, got.data());
    const Vec3 n = (x - norm.center) / norm.scale;
    int k = 3;
    for (int b = 0; b < config.positionBands; ++b) {
      const double f = std::ldexp(1.0, b);
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(got[k++], std::sin(f * n[a]), 2e-7) << "band " << b;
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(got[k++], std::cos(f * n[a]), 2e-7) << "band " << b;
    }
    EXPECT_FLOAT_EQ(got[k++], float(tau));
    for (int b = 0; b < config.timeBands; ++b) {
      const double f = std::ldexp(1.0, b);
      EXPECT_NEAR(got[k++], std::sin(f * tau), 2e-7) << "time band " << b;
      EXPECT_NEAR(got[k++], std::cos(f * tau), 2e-7) << "time band " << b;
    }
  }
}
