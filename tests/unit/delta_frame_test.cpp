// The delta frame encoding: a delta decoded on its base gives exactly the codes the frame has
// whole, so its error is the codes' (stated bounds, checked on random frames and the built-in
// scenes' motion); still nodes cost 2 bits; bad bytes and wrong bases are refused by name.
#include "mhg/wire/delta_frame.h"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <random>

#include "../support/scene_motion.h"
#include "mhg/wire/compact_frame.h"
#include "mhg/wire/convert.h"

using namespace mhg;
namespace delta = wire::delta;

namespace {

Quat randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Quat q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q;
}

bool sameCodes(const delta::Codes& a, const delta::Codes& b) {
  return a.rotation == b.rotation && a.position == b.position;
}

// Encodes `now` against `base`, decodes it on `base`, and checks the codes come back whole.
std::string roundTrip(const delta::Grid& grid, const delta::Codes& now, const delta::Codes* base) {
  std::string bytes, error;
  delta::encode(grid, now, base, &bytes);
  delta::Grid back;
  delta::Codes codes;
  EXPECT_TRUE(delta::decode(bytes, now.size(), base, base ? &grid : nullptr, &back, &codes, &error)) << error;
  EXPECT_TRUE(back == grid);
  EXPECT_TRUE(sameCodes(codes, now)) << "a delta decoded on its base is not the frame";
  return bytes;
}

struct RandomFrame {
  MotionFrame frame;
  std::vector<Vec3> anchors;
};

RandomFrame randomFrame(std::mt19937& rng, size_t n) {
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  RandomFrame r;
  r.frame.nodes.resize(n);
  r.anchors.resize(n);
  for (size_t i = 0; i < n; ++i) {
    r.frame.nodes[i].global = {randomRotation(rng), Vec3(u(rng), u(rng), u(rng))};
    r.anchors[i] = Vec3(u(rng), u(rng), u(rng));
  }
  return r;
}

}  // namespace

TEST(DeltaFrame, RandomFramesDecodeWithinTheStatedBounds) {
  std::mt19937 rng(5);
  const delta::Grid grid = delta::gridFor(Vec3::Constant(-3.0), Vec3::Constant(3.0));
  for (int trial = 0; trial < 40; ++trial) {
    const size_t n = 1 + rng() % 300;
    const RandomFrame a = randomFrame(rng, n), b = randomFrame(rng, n);
    const delta::Codes ca = delta::quantise(a.frame, a.anchors, grid);
    const delta::Codes cb = delta::quantise(b.frame, a.anchors, grid);
    roundTrip(grid, ca, nullptr);  // a key frame
    roundTrip(grid, cb, &ca);      // unrelated frames: every node changed, most sent whole
    MotionFrame back;
    delta::toFrame(grid, ca, a.anchors, &back);
    const double tBound = delta::translationErrorBound(grid, ca);
    EXPECT_LT(tBound, 0.6 * 6.0 / 65535.0);  // half a step of a grid 6 units wide, and rounding
    for (size_t i = 0; i < n; ++i) {
      const Rigid& x = a.frame.nodes[i].global;
      const Rigid& y = back.nodes[i].global;
      EXPECT_LE(x.q.angularDistance(y.q), wire::compact::rotationErrorBound());
      EXPECT_LE((x.apply(a.anchors[i]) - y.apply(a.anchors[i])).cwiseAbs().maxCoeff(), tBound) << "node " << i;
    }
  }
}

TEST(DeltaFrame, StillNodesCostTwoBitsAndSmallMovesLittle) {
  std::mt19937 rng(9);
  const size_t n = 64;
  const delta::Grid grid = delta::gridFor(Vec3::Constant(-3.0), Vec3::Constant(3.0));
  const RandomFrame a = randomFrame(rng, n);
  const delta::Codes ca = delta::quantise(a.frame, a.anchors, grid);
  EXPECT_EQ(roundTrip(grid, ca, &ca).size(), delta::kHeaderBytes + 2 * n / 8) << "nothing moved: tags only";
  // Every node turned by 1 degree about its anchor and its anchor moved by 1e-3 (a 90 Hz
  // frame of brisk motion): well under a compact frame's 10 bytes.
  MotionFrame moved = a.frame;
  for (size_t i = 0; i < n; ++i) {
    Rigid& g = moved.nodes[i].global;
    const Vec3 at = g.apply(a.anchors[i]) + Vec3(1e-3, -1e-3, 5e-4);
    g.q = Quat(Eigen::AngleAxisd(0.0175, Vec3(0.6, 0.0, 0.8))) * g.q;
    g.t = at - g.q * a.anchors[i];
  }
  const delta::Codes cm = delta::quantise(moved, a.anchors, grid);
  const size_t bytes = roundTrip(grid, cm, &ca).size();
  EXPECT_LT(bytes, delta::kHeaderBytes + 6 * n) << "small moves cost as much as whole codes";
  RecordProperty("bytes_per_node_small_moves", std::to_string(double(bytes) / n));
  // A key frame costs about what a compact frame does.
  EXPECT_LT(roundTrip(grid, ca, nullptr).size(), delta::kHeaderBytes + 12 * n);
}

TEST(DeltaFrame, ALargestComponentThatChangesIsSentWhole) {
  // 45 degrees about z turns the largest component from w to z's neighbourhood and back.
  const delta::Grid grid = delta::gridFor(Vec3::Zero(), Vec3::Ones());
  MotionFrame f;
  f.nodes.resize(3);
  const std::vector<Vec3> anchors(3, Vec3(0.5, 0.5, 0.5));
  const delta::Codes before = delta::quantise(f, anchors, grid);
  f.nodes[1].global.q = Quat(Eigen::AngleAxisd(2.0, Vec3::UnitZ()));  // z now largest
  f.nodes[2].global.q = Quat(Eigen::AngleAxisd(0.01, Vec3::UnitX()));
  const delta::Codes after = delta::quantise(f, anchors, grid);
  ASSERT_NE(after.rotation[1] >> 30, before.rotation[1] >> 30);
  roundTrip(grid, after, &before);
  roundTrip(grid, before, &after);
  // Predicted on from `before`: node 1's rotation as it is (its largest component changed),
  // node 2's turned on by as much again, and every code still one a frame could hold.
  const delta::Codes on = delta::predict(after, &before);
  EXPECT_EQ(on.rotation[1], after.rotation[1]);
  EXPECT_NE(on.rotation[2], after.rotation[2]);
  EXPECT_EQ(on.rotation[0], after.rotation[0]);
  roundTrip(grid, before, &on);
  roundTrip(grid, after, &on);
}

TEST(DeltaFrame, ChainsOfBuiltInSceneFramesStayExact) {
  // 90 Hz over the whole of each built-in scene, each frame against the prediction from the
  // two before it (the first against none, the second against the first as it is): every
  // frame decoded on the chain equals the frame sent whole, so the bounds hold all the way.
  // Against the frame before alone the frames cost more (first-order, also decoded).
  for (const std::string& name : synth::sceneNames()) {
    const test::SceneMotion m(name, 2000);
    const synth::SynthScene& s = m.scene;
    const std::vector<Vec3>& anchors = m.anchors;
    const delta::Grid grid = delta::gridFor(s.boundsMin, s.boundsMax);
    delta::Codes decoded, before;  // the receiver's last two
    delta::Grid decodedGrid;
    size_t deltaBytes = 0, firstOrderBytes = 0, frames = 0;
    const int frames90 = static_cast<int>(std::lround(90.0 * s.duration));
    for (int k = 0; k < frames90; ++k) {
      const MotionFrame frame = m.at(k / double(frames90));
      const delta::Codes now = delta::quantise(frame, anchors, grid);
      const delta::Codes against = k ? delta::predict(decoded, k > 1 ? &before : nullptr) : delta::Codes();
      std::string bytes, error;
      delta::encode(grid, now, k ? &against : nullptr, &bytes);
      delta::Codes next;
      ASSERT_TRUE(delta::decode(bytes, anchors.size(), k ? &against : nullptr, k ? &decodedGrid : nullptr, &decodedGrid,
                                &next, &error))
          << name << " frame " << k << ": " << error;
      ASSERT_TRUE(sameCodes(next, now)) << name << " frame " << k;
      if (k > 1) firstOrderBytes += roundTrip(grid, now, &decoded).size();
      before = std::move(decoded);
      decoded = std::move(next);
      MotionFrame back;
      delta::toFrame(decodedGrid, decoded, anchors, &back);
      const double tBound = delta::translationErrorBound(decodedGrid, decoded);
      for (size_t i = 0; i < anchors.size(); ++i) {
        const Rigid& g = frame.nodes[i].global;
        EXPECT_LE(g.q.angularDistance(back.nodes[i].global.q), wire::compact::rotationErrorBound());
        EXPECT_LE((g.apply(anchors[i]) - back.nodes[i].global.apply(anchors[i])).cwiseAbs().maxCoeff(), tBound);
      }
      if (k > 1) deltaBytes += bytes.size(), ++frames;
    }
    const double perNode = double(deltaBytes) / frames / anchors.size();
    const double firstOrder = double(firstOrderBytes) / frames / anchors.size();
    EXPECT_LT(perNode, 10.0) << name << ": deltas no smaller than compact frames";
    EXPECT_LT(perNode, firstOrder) << name << ": the prediction did not pay";
    RecordProperty(name + "_delta_bytes_per_node", std::to_string(perNode));
    RecordProperty(name + "_first_order_delta_bytes_per_node", std::to_string(firstOrder));
  }
}

TEST(DeltaFrame, BadBytesAreRefusedByName) {
  std::mt19937 rng(2);
  const delta::Grid grid = delta::gridFor(Vec3::Constant(-3.0), Vec3::Constant(3.0));
  const RandomFrame a = randomFrame(rng, 8), b = randomFrame(rng, 8);
  const delta::Codes ca = delta::quantise(a.frame, a.anchors, grid);
  const delta::Codes cb = delta::quantise(b.frame, a.anchors, grid);
  std::string bytes, error;
  delta::encode(grid, cb, &ca, &bytes);
  delta::Grid g;
  delta::Codes out;
  auto refused = [&](const std::string& in, size_t nodes, const delta::Codes* base, const delta::Grid* baseGrid,
                     const std::string& says) {
    error.clear();
    EXPECT_FALSE(delta::decode(in, nodes, base, baseGrid, &g, &out, &error)) << says;
    EXPECT_NE(error.find(says), std::string::npos) << error;
  };
  ASSERT_TRUE(delta::decode(bytes, 8, &ca, &grid, &g, &out, &error)) << error;
  refused("", 8, nullptr, nullptr, "less than its 17-byte header");
  refused(bytes.substr(0, bytes.size() - 1), 8, &ca, &grid, "runs past them");
  refused(bytes + "x", 8, &ca, &grid, "its nodes end at");
  refused(bytes.substr(0, delta::kHeaderBytes), 8, &ca, &grid, "too few for 8 nodes");
  refused(bytes, 9, &ca, &grid, "base has 8 nodes, not 9");
  delta::Grid other = grid;
  other.step *= 2.0f;
  refused(bytes, 8, &ca, &other, "another grid than its base");
  std::string wide = bytes;
  wide[16] = 12;
  refused(wide, 8, &ca, &grid, "rotation width (12 bits) is beyond 11");
  std::string nan = bytes;
  const float qnan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&nan[12], &qnan, 4);
  refused(nan, 8, &ca, &grid, "grid is not finite and positive");
  std::string reserved = bytes;
  reserved[delta::kHeaderBytes] = static_cast<char>(0xff);  // nodes 0-3 tagged 3
  refused(reserved, 8, &ca, &grid, "reserved tag 3");
  // A rotation delta that leaves a component's 10 bits: the base's components at 0, -1 added.
  delta::Codes low = ca, lower = ca;
  for (size_t i = 0; i < 8; ++i) low.rotation[i] = lower.rotation[i] = 1u;  // components 0, 0, 1
  lower.rotation[0] = 0u;
  delta::encode(grid, lower, &low, &bytes);
  low.rotation[0] = 0u;  // the receiver's base differs: 0 - 1 leaves the range
  refused(bytes, 8, &low, &grid, "out of its 10 bits");
}

TEST(DeltaFrame, TheDecoderNeedsEachDeltasBase) {
  std::mt19937 rng(4);
  const RandomFrame a = randomFrame(rng, 6), b = randomFrame(rng, 6);
  const delta::Grid grid = delta::gridFor(Vec3::Constant(-3.0), Vec3::Constant(3.0));
  const delta::Codes ca = delta::quantise(a.frame, a.anchors, grid);
  const delta::Codes cb = delta::quantise(b.frame, a.anchors, grid);
  auto message = [&](const delta::Codes& now, const delta::Codes* base, uint64_t id, uint64_t baseId) {
    v1::MotionFrame m;
    wire::encodeDeltaFrame(a.frame, true, grid, now, base, &m);
    m.set_frame_id(id);
    m.set_base_frame_id(baseId);
    return m;
  };
  wire::FrameDecoder decoder(a.anchors);
  MotionFrame out;
  std::string error;
  EXPECT_FALSE(decoder.decode(message(cb, &ca, 8, 7), &out, &error)) << "a delta before any base";
  EXPECT_NE(error.find("against frame 7, the last one here is 0"), std::string::npos) << error;
  EXPECT_FALSE(wire::decodeFrame(message(cb, &ca, 8, 7), a.anchors, &out)) << "decoded without its base";
  ASSERT_TRUE(decoder.decode(message(ca, nullptr, 7, 0), &out, &error)) << error;
  EXPECT_EQ(out.nodes.size(), 6u);
  EXPECT_TRUE(wire::decodeFrame(message(ca, nullptr, 7, 0), a.anchors, &out)) << "a key frame stands alone";
  // A malformed delta is dropped and the base kept.
  v1::MotionFrame broken = message(cb, &ca, 8, 7);
  broken.mutable_compact_delta()->pop_back();
  EXPECT_FALSE(decoder.decode(broken, &out, &error));
  v1::MotionFrame twoFields = message(cb, &ca, 8, 7);
  twoFields.set_global(std::string(6 * 28, '\0'));
  EXPECT_FALSE(decoder.decode(twoFields, &out, &error));
  EXPECT_NE(error.find("more than one field"), std::string::npos) << error;
  ASSERT_TRUE(decoder.decode(message(cb, &ca, 8, 7), &out, &error)) << error;
  MotionFrame whole;
  delta::toFrame(grid, cb, a.anchors, &whole);
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(out.nodes[i].global.q.coeffs(), whole.nodes[i].global.q.coeffs());
    EXPECT_EQ(out.nodes[i].global.t, whole.nodes[i].global.t);
    EXPECT_EQ(out.nodes[i].local.P, Vec3(a.frame.nodes[i].local.P.cast<float>().cast<double>()));
  }
  EXPECT_FALSE(decoder.decode(message(ca, &cb, 9, 7), &out, &error)) << "a base already replaced";
  // Against 8 moved on from 7: the receiver holds both, and decodes the codes whole.
  const delta::Codes predicted = delta::predict(cb, &ca);
  v1::MotionFrame onTwo = message(ca, &predicted, 9, 8);
  onTwo.set_prior_frame_id(6);
  EXPECT_FALSE(decoder.decode(onTwo, &out, &error)) << "a prior the receiver does not hold";
  EXPECT_NE(error.find("moves on from frame 6, the one before the last here is 7"), std::string::npos) << error;
  onTwo.set_prior_frame_id(7);
  ASSERT_TRUE(decoder.decode(onTwo, &out, &error)) << error;
  delta::toFrame(grid, ca, a.anchors, &whole);
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(out.nodes[i].global.t, whole.nodes[i].global.t);
  decoder.reset();
  EXPECT_FALSE(decoder.decode(message(ca, &cb, 10, 9), &out, &error)) << "a base from before the reset";
}
