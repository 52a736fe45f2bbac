// The served node networks: the kernels (every instruction set's copy, float32 and float16
// weights) against Eigen's products, on the shapes serving meets, and the positional encoding
// against sin and cos of every band.
#include "mhg/hierarchy/node_network.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iterator>
#include <random>
#include <stdexcept>

#include "../support/random_tree.h"
#include "mhg/hierarchy/motion_engine.h"
#include "mhg/math/half.h"

using namespace mhg;

namespace {

// Every instruction set the kernels have a copy for, by its MHG_SIMD cap ("" is the widest).
const char* const kLevels[] = {"", "avx2", "portable"};

// Runs `f` with the kernels capped at `level`.
template <typename F>
void atLevel(const char* level, F f) {
  if (*level) setenv("MHG_SIMD", level, 1);
  f();
  unsetenv("MHG_SIMD");
}

// The networks with every weight rounded to binary16: what float16 serving computes with.
NetworkBank roundedToHalf(const NetworkBank& bank) {
  std::vector<NodeNetwork> nets = bank.networks();
  for (NodeNetwork& n : nets)
    for (DenseLayer& l : n.layers)
      for (float& w : l.weight) w = halfValue(halfBits(w));
  return NetworkBank(bank.config(), bank.normalization(), std::move(nets));
}

// Outputs of every node for random inputs: served kernels (in `precision`) vs Eigen's products
// over the same weights, largest gap relative to the largest output.
double worstGap(const NetworkConfig& config, int nodes, unsigned seed, WeightPrecision precision) {
  const NetworkBank floats = NetworkBank::random(config, {}, nodes, seed);
  const NetworkBank served = floats.withPrecision(precision);
  const NetworkBank reference = precision == WeightPrecision::Float16 ? roundedToHalf(floats) : floats;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> x(config.inputDim());
  double worst = 0.0;
  for (int n = 0; n < nodes; ++n) {
    for (float& v : x) v = u(rng);
    float a[NetworkConfig::kOutputDim], b[NetworkConfig::kOutputDim];
    served.forward(n, x.data(), a);
    reference.forwardReference(n, x.data(), b);
    double scale = 1e-3;
    for (float v : b) scale = std::max(scale, double(std::abs(v)));
    for (int k = 0; k < NetworkConfig::kOutputDim; ++k) worst = std::max(worst, std::abs(a[k] - b[k]) / scale);
  }
  return worst;
}

const char* nameOf(WeightPrecision p) { return p == WeightPrecision::Float16 ? "float16" : "float32"; }

}  // namespace

TEST(NodeNetworks, ServingKernelsEqualEigensProducts) {
  const std::vector<NetworkConfig> shapes = {
      {},               // the served default: 40 inputs, 4 x 64
      {10, 6, 256, 8},  // the paper's 8 x 256 with 10 and 6 bands
      {0, 0, 80, 2},    // a block of 64 and one of 16; 4 inputs
      {2, 1, 12, 1},    // narrower than a block
      {4, 6, 1, 3},     // one unit wide
  };
  for (const char* level : kLevels)
    for (WeightPrecision p : {WeightPrecision::Float32, WeightPrecision::Float16})
      atLevel(level, [&] {
        for (const NetworkConfig& c : shapes)
          EXPECT_LT(worstGap(c, 9, 5, p), 1e-5) << (*level ? level : "widest") << ", " << nameOf(p) << ": " << c.width
                                                << " wide, " << c.hiddenLayers << " layers";
      });
}

// A whole motion step on every instruction set: the same transforms, bit for bit (the kernels
// make the same sums in the same order, without fused multiply-adds).
TEST(NodeNetworks, EveryInstructionSetStepsAlike) {
  for (int nodes : {64, 256})
    for (WeightPrecision p : {WeightPrecision::Float32, WeightPrecision::Float16}) {
      auto tree = std::make_shared<const MotionTree>(test::randomTree(nodes, 4));
      const auto floats = test::randomBank(nodes, 6);
      ControlState state;
      state.nodes.resize(nodes);
      state.nodes[3].scaleRot = 0.5;  // an edit or two, as a served scene has
      state.nodes[5].warp.speed = 2.0;
      std::vector<MotionFrame> frames(std::size(kLevels));
      for (size_t k = 0; k < frames.size(); ++k)
        atLevel(kLevels[k], [&] {  // the kernels are chosen when the networks are packed
          const MotionEngine engine(tree, std::make_shared<NetworkBank>(floats->withPrecision(p)));
          engine.evaluate(0.3, state, &frames[k]);
        });
      for (size_t k = 1; k < frames.size(); ++k)
        for (int n = 0; n < nodes; ++n) {
          const Rigid& a = frames[0].nodes[n].global;
          const Rigid& b = frames[k].nodes[n].global;
          EXPECT_EQ(a.q.coeffs(), b.q.coeffs()) << kLevels[k] << ", " << nameOf(p) << ", node " << n;
          EXPECT_EQ(a.t, b.t) << kLevels[k] << ", " << nameOf(p) << ", node " << n;
        }
    }
}

// Float16 weights beyond its range are refused by name, not served as infinities.
TEST(NodeNetworks, AWeightBeyondHalfRangeIsRefused) {
  NetworkBank bank = NetworkBank::random(NetworkConfig{}, {}, 3, 1);
  std::vector<NodeNetwork> nets = bank.networks();
  nets[2].layers[1].weight[5] = 1e5f;
  const NetworkBank big(bank.config(), bank.normalization(), std::move(nets));
  try {
    (void)big.withPrecision(WeightPrecision::Float16);
    FAIL() << "a weight of 1e5 was packed as float16";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("node 2"), std::string::npos) << e.what();
  }
  EXPECT_EQ(big.withPrecision(WeightPrecision::Float32).precision(), WeightPrecision::Float32);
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
