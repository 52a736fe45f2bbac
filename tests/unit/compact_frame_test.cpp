#include "mhg/wire/compact_frame.h"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <random>

#include "../support/scene_motion.h"
#include "mhg/imaging/image.h"
#include "mhg/imaging/orbit.h"
#include "mhg/math/so3.h"
#include "mhg/splat/rasterizer.h"

using namespace mhg;
namespace compact = wire::compact;

namespace {

double angleBetween(const Quat& a, const Quat& b) { return a.angularDistance(b); }

Quat randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Quat q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q;
}

}  // namespace

TEST(CompactFrame, RotationErrorIsWithinItsBound) {
  const double bound = compact::rotationErrorBound();
  EXPECT_LT(bound, 5e-3);  // about 0.28 degrees
  std::mt19937 rng(7);
  std::vector<Quat> cases = {Quat::Identity(), Quat(0.5, 0.5, 0.5, 0.5), Quat(0.5, -0.5, 0.5, -0.5),
                             Quat(0, 1, 0, 0), Quat(0, 0, 0, -1),        Quat(-1, 0, 0, 0)};
  const double h = std::sqrt(0.5);
  cases.push_back(Quat(h, h, 0, 0));
  cases.push_back(Quat(h, -h, 0, 0));
  cases.push_back(Quat(0, 0, -h, h));
  for (int i = 0; i < 200000; ++i) cases.push_back(randomRotation(rng));
  double worst = 0.0, sum = 0.0;
  for (const Quat& q : cases) {
    const double e = angleBetween(q, compact::unpackRotation(compact::packRotation(q)));
    worst = std::max(worst, e);
    sum += e;
  }
  EXPECT_LE(worst, bound);
  // The bound is not loose by orders of magnitude: random rotations come within 3x of it.
  EXPECT_GT(worst, bound / 3.0);
  RecordProperty("rotation_error_bound_rad", std::to_string(bound));
  RecordProperty("rotation_error_worst_rad", std::to_string(worst));
  RecordProperty("rotation_error_mean_rad", std::to_string(sum / cases.size()));
}

TEST(CompactFrame, AnyCodeDecodesToAUnitRotation) {
  // A peer's bytes are arbitrary: every code still gives a unit quaternion.
  std::mt19937 rng(3);
  for (int i = 0; i < 100000; ++i) {
    const uint32_t code = rng();
    EXPECT_NEAR(compact::unpackRotation(code).norm(), 1.0, 1e-12) << code;
  }
  EXPECT_NEAR(compact::unpackRotation(0xFFFFFFFFu).norm(), 1.0, 1e-12);
}

TEST(CompactFrame, RandomFramesDecodeWithinTheStatedBounds) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const double rotationBound = compact::rotationErrorBound();
  for (int trial = 0; trial < 50; ++trial) {
    const size_t n = 1 + rng() % 300;
    MotionFrame frame;
    frame.nodes.resize(n);
    std::vector<Vec3> anchors(n);
    for (size_t i = 0; i < n; ++i) {
      frame.nodes[i].global = {randomRotation(rng), Vec3(u(rng), u(rng), u(rng))};
      anchors[i] = Vec3(u(rng), u(rng), u(rng));
    }
    std::string bytes;
    compact::encode(frame, anchors, &bytes);
    ASSERT_EQ(bytes.size(), compact::kHeaderBytes + compact::kNodeBytes * n);
    const double translationBound = compact::translationErrorBound(bytes);
    EXPECT_GT(translationBound, 0.0);
    EXPECT_LT(translationBound, 12.0 / 65535.0);  // half a step of a box at most 24 units wide
    MotionFrame back;
    std::string error;
    ASSERT_TRUE(compact::decode(bytes, anchors, &back, &error)) << error;
    ASSERT_EQ(back.nodes.size(), n);
    for (size_t i = 0; i < n; ++i) {
      const Rigid& a = frame.nodes[i].global;
      const Rigid& b = back.nodes[i].global;
      EXPECT_LE(angleBetween(a.q, b.q), rotationBound);
      const Vec3 da = a.apply(anchors[i]) - b.apply(anchors[i]);
      EXPECT_LE(da.cwiseAbs().maxCoeff(), translationBound) << "node " << i;
      // A point r from the anchor moves by at most r times the angle, plus the anchor's error.
      const Vec3 r(0.3, -0.2, 0.1);
      const Vec3 x = anchors[i] + r;
      EXPECT_LE((a.apply(x) - b.apply(x)).norm(), r.norm() * rotationBound + std::sqrt(3.0) * translationBound);
    }
  }
}

TEST(CompactFrame, OneNodeAndStillNodesAreExact) {
  // A box of zero size (one node, or all anchors in one place) has step 0 and loses nothing.
  MotionFrame frame;
  frame.nodes.resize(1);
  frame.nodes[0].global = {Quat::Identity(), Vec3(0.25, -0.5, 1.0)};
  const std::vector<Vec3> anchors = {Vec3(1.0, 2.0, 3.0)};
  std::string bytes;
  compact::encode(frame, anchors, &bytes);
  MotionFrame back;
  std::string error;
  ASSERT_TRUE(compact::decode(bytes, anchors, &back, &error)) << error;
  EXPECT_LT((back.nodes[0].global.t - frame.nodes[0].global.t).norm(), 1e-6);
  EXPECT_LT(angleBetween(back.nodes[0].global.q, Quat::Identity()), 1e-12);
}

TEST(CompactFrame, BadBytesAreRefusedByName) {
  MotionFrame frame, back;
  frame.nodes.resize(4);
  const std::vector<Vec3> anchors(4, Vec3(0.1, 0.2, 0.3));
  std::string bytes, error;
  compact::encode(frame, anchors, &bytes);
  ASSERT_TRUE(compact::decode(bytes, anchors, &back, &error));
  EXPECT_FALSE(compact::decode(bytes.substr(0, bytes.size() - 1), anchors, &back, &error));
  EXPECT_NE(error.find("4 nodes need 64"), std::string::npos) << error;
  EXPECT_FALSE(compact::decode(bytes, std::vector<Vec3>(5), &back, &error));
  EXPECT_FALSE(compact::decode("", {}, &back, &error));
  std::string nonFinite = bytes;
  const float inf = std::numeric_limits<float>::infinity();
  std::memcpy(&nonFinite[4], &inf, 4);
  EXPECT_FALSE(compact::decode(nonFinite, anchors, &back, &error));
  EXPECT_NE(error.find("not finite"), std::string::npos) << error;
  std::string negative = bytes;
  const float minus = -1.0f;
  std::memcpy(&negative[12], &minus, 4);
  EXPECT_FALSE(compact::decode(negative, anchors, &back, &error));
  EXPECT_EQ(compact::translationErrorBound(negative), 0.0);
}

// Every built-in scene, at several times: decoded within the bounds, and the frame rendered
// with the decoded transforms within 50 dB of the frame rendered with the float ones.
TEST(CompactFrame, BuiltInScenesRenderAsWithFloats) {
  for (const std::string& name : synth::sceneNames()) {
    const test::SceneMotion m(name, 20000);
    const synth::SynthScene& s = m.scene;
    const std::vector<Vec3>& anchors = m.anchors;
    const int w = 640, h = 360;
    const Camera cam = OrbitView::framing(s.boundsMin, s.boundsMax, 0.8, w, h, 0.6).camera(w, h);
    double worstDb = 1e9;
    for (double t : {0.0, 0.23, 0.61, 0.9}) {
      const MotionFrame frame = m.at(t);
      MotionFrame back;
      std::string bytes, error;
      compact::encode(frame, anchors, &bytes);
      ASSERT_TRUE(compact::decode(bytes, anchors, &back, &error)) << error;
      std::vector<Rigid> floats, decoded;
      for (size_t i = 0; i < frame.nodes.size(); ++i) {
        const Rigid& g = frame.nodes[i].global;
        // What the float encoding carries: float32 of each value.
        floats.push_back(
            {Quat(float(g.q.w()), float(g.q.x()), float(g.q.y()), float(g.q.z())), g.t.cast<float>().cast<double>()});
        decoded.push_back(back.nodes[i].global);
        EXPECT_LE(angleBetween(g.q, back.nodes[i].global.q), compact::rotationErrorBound());
        EXPECT_LE((g.apply(anchors[i]) - back.nodes[i].global.apply(anchors[i])).cwiseAbs().maxCoeff(),
                  compact::translationErrorBound(bytes));
      }
      const Image a = splat::render(s.cloud, cam, {}, &floats);
      const Image b = splat::render(s.cloud, cam, {}, &decoded);
      worstDb = std::min(worstDb, psnr(a, b));
    }
    EXPECT_GE(worstDb, 50.0) << name;
    RecordProperty(name + "_compact_vs_float_psnr", std::to_string(worstDb));
  }
}
