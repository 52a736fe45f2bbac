#include <gtest/gtest.h>

#include "../support/random_tree.h"
#include "mhg/synth/scenes.h"
#include "mhg/wire/convert.h"

using namespace mhg;

namespace {

// A frame of random networks on `tree`, at version 12345.
MotionFrame frameOf(const std::shared_ptr<const MotionTree>& tree) {
  MotionEngine engine(tree, test::randomBank(tree->size(), 3));
  ControlState s;
  s.nodes.resize(tree->size());
  s.version = 12345;
  MotionFrame f;
  engine.evaluate(0.4, s, &f);
  return f;
}

// The fields a pushed frame carries besides the motion, at realistic sizes.
v1::MotionFrame pushedMessage() {
  v1::MotionFrame msg;
  msg.set_seq(1000000);
  msg.set_server_time_us(1760000000000000);
  return msg;
}

}  // namespace

TEST(Wire, FrameRoundTripAndSize) {
  for (int nodes : {8, 64, 256}) {
    const auto tree = std::make_shared<const MotionTree>(test::randomTree(nodes, 2));
    const MotionFrame f = frameOf(tree);
    v1::MotionFrame msg = pushedMessage();
    wire::encodeFrame(f, {}, {}, &msg);
    // The global part is 28 bytes per node; the whole frame stays within 32 bytes per node.
    EXPECT_EQ(msg.global().size(), 28u * nodes);
    EXPECT_LE(msg.ByteSizeLong(), 32u * nodes) << nodes;
    MotionFrame back;
    ASSERT_TRUE(wire::decodeFrame(msg, &back));
    EXPECT_EQ(back.version, 12345u);
    // A client that asked for compact frames reads the floats of a server that has none.
    ASSERT_TRUE(wire::decodeFrame(msg, wire::anchorsOf(*tree), &back));
    for (int n = 0; n < nodes; ++n)
      EXPECT_LT((back.nodes[n].global.apply(Vec3(1, 1, 1)) - f.nodes[n].global.apply(Vec3(1, 1, 1))).norm(), 1e-5);
    wire::encodeFrame(f, wire::frameFormat(v1::FRAME_ENCODING_FLOAT, true), {}, &msg);
    ASSERT_TRUE(wire::decodeFrame(msg, &back));
    EXPECT_LT((back.nodes[3].local.P - f.nodes[3].local.P).norm(), 1e-5);
    msg.set_node_count(nodes + 1);
    EXPECT_FALSE(wire::decodeFrame(msg, &back));
  }
  // A peer's node count never sizes an allocation by itself (found by wire_fuzz: 4 billion
  // nodes and a few bytes was 112 GB of zeros before the size check).
  v1::MotionFrame huge;
  huge.set_node_count(4000000000u);
  huge.set_global(std::string(28, '\0'));
  MotionFrame back;
  EXPECT_FALSE(wire::decodeFrame(huge, &back));
  // Nor does an empty frame touch a null pointer (wire_fuzz, UBSan: memcpy from an empty vector).
  v1::MotionFrame empty;
  EXPECT_TRUE(wire::decodeFrame(empty, &back));
  EXPECT_TRUE(back.nodes.empty());
}

TEST(Wire, CompactFramesFitTwelveBytesANode) {
  // A pushed frame with every field set as the server sets it (seq, time, version, node count,
  // timestamp); the 24-byte box is shared by the nodes.
  for (int nodes : {64, 256, 1024}) {
    const auto tree = std::make_shared<const MotionTree>(test::randomTree(nodes, 2));
    const MotionFrame f = frameOf(tree);
    v1::MotionFrame msg = pushedMessage();
    const std::vector<Vec3> anchors = wire::anchorsOf(*tree);
    wire::encodeFrame(f, wire::frameFormat(v1::FRAME_ENCODING_COMPACT, false), anchors, &msg);
    EXPECT_TRUE(msg.global().empty());
    EXPECT_LE(msg.ByteSizeLong(), 12u * nodes) << nodes;
    RecordProperty("compact_bytes_per_node_" + std::to_string(nodes),
                   std::to_string(double(msg.ByteSizeLong()) / nodes));
    MotionFrame back;
    ASSERT_TRUE(wire::decodeFrame(msg, anchors, &back));
    EXPECT_EQ(back.version, 12345u);
    EXPECT_EQ(back.nodes.size(), size_t(nodes));
    // Without matching anchors a compact frame is refused, not misread.
    EXPECT_FALSE(wire::decodeFrame(msg, std::vector<Vec3>(nodes - 1), &back));
    // An encoding this build does not know is sent as floats.
    EXPECT_EQ(wire::frameFormat(static_cast<v1::FrameEncoding>(7), false).encoding, v1::FRAME_ENCODING_FLOAT);
  }
}

TEST(Wire, GaussianBlocksReassembleTheCloud) {
  const synth::SynthScene s = synth::makeScene("robot_arm", {1, 3000, 3});
  GaussianCloud out;
  out.resize(s.cloud.size(), s.cloud.shDegree);
  for (size_t first = 0; first < s.cloud.size(); first += 1024) {
    v1::GaussianBlock b;
    wire::encodeGaussians(s.cloud, first, std::min<size_t>(1024, s.cloud.size() - first), &b);
    std::string err;
    ASSERT_TRUE(wire::decodeGaussians(b, &out, &err)) << err;
  }
  EXPECT_EQ(out.positions, s.cloud.positions);
  EXPECT_EQ(out.fRest, s.cloud.fRest);
  EXPECT_EQ(out.nodeIds, s.cloud.nodeIds);
  v1::GaussianBlock b;
  wire::encodeGaussians(s.cloud, 0, 10, &b);
  b.set_first(2995);
  std::string err;
  EXPECT_FALSE(wire::decodeGaussians(b, &out, &err));
  EXPECT_NE(err.find("does not fit"), std::string::npos);
}

TEST(Wire, NodesAndState) {
  const synth::SynthScene s = synth::makeScene("pendulum", {1, 1000, 0});
  for (const MotionNode& m : s.tree.nodes()) {
    const MotionNode back = wire::fromProto(wire::toProto(m));
    EXPECT_EQ(back.name, m.name);
    EXPECT_EQ(back.edge, m.edge);
    EXPECT_EQ(back.parent, m.parent);
  }
  v1::Node bad = wire::toProto(s.tree.node(1));
  bad.set_edge(v1::EDGE_TYPE_UNSPECIFIED);
  EXPECT_THROW(wire::fromProto(bad), std::invalid_argument);
  ControlState st;
  st.nodes.resize(4);
  st.nodes[2].freeze = FreezeMode::Hold;
  st.nodes[3].warp.hold = 0.25;
  st.selections.push_back({"a", 1, 2});
  v1::ControlState msg;
  wire::encodeState(st, 0.5, 1760000000000000, &msg);
  EXPECT_EQ(msg.nodes_size(), 4);
  EXPECT_EQ(msg.nodes(2).freeze(), v1::FREEZE_MODE_HOLD);
  EXPECT_TRUE(msg.nodes(3).has_hold());
  EXPECT_FALSE(msg.nodes(1).has_hold());
  EXPECT_EQ(msg.selections(0).node(), 2);
  EXPECT_EQ(msg.playback().time(), 0.5);
  EXPECT_EQ(msg.playback().server_time_us(), 1760000000000000);
}
