// The precision the node networks are served in: float16 on every built-in scene, its motion
// within the stated bound of float32's and its renders within 50 dB; float32 where the bound or
// the range would not hold.
#include "mhg/server/served_precision.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "../support/random_tree.h"
#include "mhg/hierarchy/motion_engine.h"
#include "mhg/imaging/image.h"
#include "mhg/imaging/orbit.h"
#include "mhg/networks/built_in.h"
#include "mhg/splat/rasterizer.h"

using namespace mhg;
using server::choosePrecision;

TEST(ServedPrecision, Float16HoldsItsBoundOnEveryBuiltInScene) {
  for (const char* scene : {"robot_arm", "pendulum", "branching"}) {
    networks::BuiltInOptions o;
    o.scene = scene;
    o.gaussians = 2000;
    o.shDegree = 0;
    o.fitSteps = 300;  // fitted networks, as served, in a fifth of the default's time
    const networks::Model m = networks::builtInModel(o, [](const std::string&) {});
    const server::ServedPrecision p = choosePrecision(m.bundle.tree, m.networks, WeightPrecision::Float16);
    EXPECT_EQ(p.networks->precision(), WeightPrecision::Float16) << scene << ": " << p.summary;
    EXPECT_LE(p.gap.maxRotationDeg, server::PrecisionBound{}.rotationDeg) << scene;
    EXPECT_LE(p.gap.maxPosition, server::PrecisionBound{}.position) << scene;
    EXPECT_GT(p.gap.maxRotationDeg + p.gap.maxPosition, 0.0) << scene << ": the halves changed nothing?";
    EXPECT_NE(p.summary.find("float16"), std::string::npos) << p.summary;
    std::printf("%s: %s\n", scene, p.summary.c_str());

    // Rendered, the two precisions' frames are as alike as the compact encoding's and floats'.
    auto tree = std::make_shared<const MotionTree>(m.bundle.tree);
    const MotionEngine floats(tree, m.networks), halves(tree, p.networks);
    ControlState rest;
    rest.nodes.resize(tree->size());
    Vec3 lo = Vec3::Constant(1e30), hi = Vec3::Constant(-1e30);
    for (size_t i = 0; i < m.bundle.cloud.size(); ++i) {
      lo = lo.cwiseMin(m.bundle.cloud.position(i).cast<double>());
      hi = hi.cwiseMax(m.bundle.cloud.position(i).cast<double>());
    }
    const int w = 640, h = 360;
    const Camera cam = OrbitView::framing(lo, hi, 0.8, w, h, 0.6).camera(w, h);
    double worstDb = 1e9;
    for (double t : {0.0, 0.23, 0.61, 0.9}) {
      MotionFrame a, b;
      floats.evaluate(t, rest, &a);
      halves.evaluate(t, rest, &b);
      std::vector<Rigid> ga, gb;
      for (size_t n = 0; n < a.nodes.size(); ++n) {
        ga.push_back(a.nodes[n].global);
        gb.push_back(b.nodes[n].global);
      }
      worstDb = std::min(
          worstDb, psnr(splat::render(m.bundle.cloud, cam, {}, &ga), splat::render(m.bundle.cloud, cam, {}, &gb)));
    }
    EXPECT_GE(worstDb, 50.0) << scene;
    RecordProperty(std::string(scene) + "_float16_vs_float32_psnr", std::to_string(worstDb));
    std::printf("%s: renders %.1f dB from float32's\n", scene, worstDb);
  }
}

TEST(ServedPrecision, BeyondTheBoundItServesFloat32AndSaysWhy) {
  const int nodes = 16;
  const MotionTree tree = test::randomTree(nodes, 3);
  const auto floats = test::randomBank(nodes, 2);
  const server::ServedPrecision tight =
      choosePrecision(tree, floats, WeightPrecision::Float16, server::PrecisionBound{1e-9, 1e-12});
  EXPECT_EQ(tight.networks, floats);
  EXPECT_GT(tight.gap.maxRotationDeg, 1e-9);
  EXPECT_NE(tight.summary.find("beyond the bound"), std::string::npos) << tight.summary;

  const server::ServedPrecision asked = choosePrecision(tree, floats, WeightPrecision::Float32);
  EXPECT_EQ(asked.networks, floats);
  EXPECT_EQ(asked.gap.maxRotationDeg, 0.0);
}

TEST(ServedPrecision, WithoutHardwareWideningItServesFloat32) {
  const int nodes = 4;
  const MotionTree tree = test::randomTree(nodes, 3);
  const auto floats = test::randomBank(nodes, 2);
  setenv("MHG_SIMD", "portable", 1);
  const server::ServedPrecision p = choosePrecision(tree, floats, WeightPrecision::Float16);
  unsetenv("MHG_SIMD");
  EXPECT_EQ(p.networks, floats);
  EXPECT_NE(p.summary.find("only in software"), std::string::npos) << p.summary;
}

TEST(ServedPrecision, AWeightBeyondHalfRangeServesFloat32) {
  const int nodes = 4;
  const MotionTree tree = test::randomTree(nodes, 3);
  std::vector<NodeNetwork> nets = test::randomBank(nodes, 2)->networks();
  nets[1].layers[0].weight[0] = -7e4f;
  const auto floats = std::make_shared<NetworkBank>(NetworkConfig{}, InputNormalization{}, std::move(nets));
  const server::ServedPrecision p = choosePrecision(tree, floats, WeightPrecision::Float16);
  EXPECT_EQ(p.networks->precision(), WeightPrecision::Float32);
  EXPECT_NE(p.summary.find("beyond float16's range"), std::string::npos) << p.summary;
}

TEST(ServedPrecision, ParsesItsTwoNames) {
  WeightPrecision p = WeightPrecision::Float32;
  EXPECT_TRUE(server::parsePrecision("float16", &p));
  EXPECT_EQ(p, WeightPrecision::Float16);
  EXPECT_TRUE(server::parsePrecision("float32", &p));
  EXPECT_EQ(p, WeightPrecision::Float32);
  EXPECT_FALSE(server::parsePrecision("half", &p));
  EXPECT_EQ(p, WeightPrecision::Float32);
}
