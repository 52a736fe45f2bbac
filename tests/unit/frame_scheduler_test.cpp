// The push scheduler: a sink may remove itself from inside its own push (a stream whose client
// went away is finished by the failed write), and the others keep being served; a scheduler
// that is behind schedule still lets streams join and leave.
#include "frame_scheduler.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <thread>

#include "../support/random_tree.h"
#include "mhg/wire/convert.h"

using namespace mhg;

namespace {

struct CountingSink : server::FrameSink {
  std::atomic<int> pushes{0};
  server::FrameScheduler* removeFrom = nullptr;  // set: removes itself on its first push
  std::chrono::microseconds takes{0};            // how long a push takes
  std::atomic<bool> stalled{false};              // reports itself congested
  wire::FrameFormat format;
  std::vector<std::string> messages;  // each push's bytes, when `keep`
  bool keep = false;
  std::atomic<size_t> encodingsSeen{0};
  std::atomic<int> skips{0};
  uint64_t lastRound = 0, roundBefore = 0;  // the rounds of the last two frames kept: a delta's base and prior
  void skipped() override { ++skips; }
  void pushFrame(server::RoundFrame& frame) override {
    ++pushes;
    if (keep) {
      std::vector<grpc::Slice> slices;
      EXPECT_TRUE(frame.message(format, pushes, lastRound, roundBefore).Dump(&slices).ok());
      roundBefore = lastRound;
      lastRound = frame.id();
      std::string bytes;
      for (const grpc::Slice& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
      messages.push_back(bytes);
      encodingsSeen = frame.encodings();
    }
    if (takes.count()) std::this_thread::sleep_for(takes);
    if (removeFrom) removeFrom->remove(this);
  }
  bool congested() const override { return stalled; }
};

// A random 8-node scene whose motion the scheduler evaluates.
struct RandomScene {
  std::shared_ptr<const MotionTree> tree = std::make_shared<const MotionTree>(test::randomTree(8, 3));
  std::shared_ptr<const MotionEngine> engine = std::make_shared<const MotionEngine>(tree, test::randomBank(8, 3));
  MotionController controller{engine, 2.0, 1.0};
  std::vector<Vec3> anchors() const { return wire::anchorsOf(*tree); }
  wire::delta::Grid grid() const { return wire::delta::gridFor(Vec3::Constant(-4.0), Vec3::Constant(4.0)); }
};

}  // namespace

TEST(FrameScheduler, ASinkCanRemoveItselfWhileBeingPushed) {
  const RandomScene scene;
  server::FrameScheduler scheduler(scene.controller, scene.anchors(), scene.grid());
  CountingSink leaving, staying;
  leaving.removeFrom = &scheduler;
  scheduler.set(&leaving, 200.0);
  scheduler.set(&staying, 200.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  EXPECT_EQ(leaving.pushes.load(), 1);
  EXPECT_GE(staying.pushes.load(), 10) << "the scheduler stalled after a sink removed itself";
  scheduler.stop();
}

TEST(FrameScheduler, StreamsJoinAndLeaveWhileItIsBehindSchedule) {
  // A 1000 Hz sink whose push takes 3 ms keeps the scheduler permanently behind (on a loaded
  // 2-core machine a slow frame evaluation does the same). Holding the lock through a round
  // would then keep set() and remove() (gRPC's threads) out for good.
  const RandomScene scene;
  server::FrameScheduler scheduler(scene.controller, scene.anchors(), scene.grid());
  CountingSink slow, joining;
  slow.takes = std::chrono::milliseconds(3);
  scheduler.set(&slow, 1000.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));

  // Whether `call` returns within a second. (If it does not, the scheduler's teardown hangs
  // too, after the failure is printed.)
  auto within = [](std::function<void()> call) {
    auto done = std::make_shared<std::atomic<bool>>(false);
    std::thread([call, done] {
      call();
      *done = true;
    }).detach();
    for (int waited = 0; waited < 100 && !*done; ++waited) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return done->load();
  };
  ASSERT_TRUE(within([&] { scheduler.set(&joining, 100.0); })) << "set() waited behind a scheduler that is behind";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_GE(joining.pushes.load(), 5);
  ASSERT_TRUE(within([&] { scheduler.remove(&slow); })) << "remove() waited behind a scheduler that is behind";
  const int after = slow.pushes.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(slow.pushes.load(), after) << "pushed to after remove() returned";
  scheduler.stop();
}

TEST(FrameScheduler, AStalledSinkCostsNoEvaluation) {
  const RandomScene scene;
  server::FrameScheduler scheduler(scene.controller, scene.anchors(), scene.grid());
  CountingSink stalled;
  stalled.stalled = true;
  scheduler.set(&stalled, 1000.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(scheduler.framesEvaluated(), 0u) << "rounds of a congested sink alone were evaluated";
  EXPECT_GE(scheduler.roundsSkipped(), 20u);
  EXPECT_EQ(stalled.pushes.load(), 0);
  // Told of every round it missed (read after the count, which rounds go on adding to).
  const uint64_t skipped = scheduler.roundsSkipped(), told = stalled.skips.load();
  EXPECT_GE(told, skipped);
  EXPECT_LE(told, skipped + 5);
  // Beside a sink that reads, it takes the frames made anyway (replacing its waiting one).
  CountingSink reading;
  scheduler.set(&reading, 1000.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_GE(scheduler.framesEvaluated(), 20u);
  EXPECT_GE(stalled.pushes.load(), 20);
  scheduler.stop();
}

TEST(FrameScheduler, AKickPushesEverySinkBeforeItsNextSlot) {
  RandomScene scene;
  server::FrameScheduler scheduler(scene.controller, scene.anchors(), scene.grid());
  CountingSink slow, slower;
  scheduler.set(&slow, 2.0);
  scheduler.set(&slower, 0.5);
  // After any grid push of the 2 Hz sink, its next slot is 500 ms away.
  for (int i = 0; i < 100 && slow.pushes == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const int before = slow.pushes, beforeSlower = slower.pushes;
  const auto kicked = std::chrono::steady_clock::now();
  scheduler.kick();
  while (slow.pushes == before && std::chrono::steady_clock::now() - kicked < std::chrono::milliseconds(400))
    std::this_thread::yield();
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - kicked).count();
  EXPECT_EQ(slow.pushes, before + 1);
  EXPECT_EQ(slower.pushes, beforeSlower + 1);
  EXPECT_LT(ms, 100.0) << "the kick waited for the grid";
  scheduler.stop();
}

TEST(FrameScheduler, SinksOfOneRoundShareOneSerialisationPerFormat) {
  const RandomScene scene;
  server::FrameScheduler scheduler(scene.controller, scene.anchors(), scene.grid());
  CountingSink a, b, c;
  a.keep = b.keep = c.keep = true;
  c.format.encoding = v1::FRAME_ENCODING_COMPACT;
  scheduler.set(&a, 50.0);
  scheduler.set(&b, 50.0);
  scheduler.set(&c, 50.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  scheduler.stop();
  ASSERT_GE(a.messages.size(), 3u);
  // A message is the seq field (tag, varint), then the round's body.
  auto body = [](const std::string& m) {
    size_t at = 1;
    while (at < m.size() && (static_cast<uint8_t>(m[at]) & 0x80)) ++at;
    return m.substr(at + 1);
  };
  std::set<std::string> bodiesOfA;
  for (const std::string& m : a.messages) bodiesOfA.insert(body(m));
  size_t shared = 0;
  for (const std::string& m : b.messages) shared += bodiesOfA.count(body(m));
  EXPECT_GE(shared + 1, b.messages.size()) << "streams of one round got different bytes";
  const size_t rounds = std::min(a.messages.size(), c.messages.size());
  for (size_t i = 0; i < rounds; ++i) {
    v1::MotionFrame fa, fc;
    ASSERT_TRUE(fa.ParseFromString(a.messages[i]));
    ASSERT_TRUE(fc.ParseFromString(c.messages[i]));
    EXPECT_EQ(fa.seq(), i + 1);
    EXPECT_EQ(fa.node_count(), 8u);
    EXPECT_EQ(fa.global().size(), 8u * 28u);
    EXPECT_TRUE(fa.compact().empty());
    EXPECT_TRUE(fc.global().empty());
    EXPECT_EQ(fc.compact().size(), 24u + 8u * 10u);
    EXPECT_EQ(fa.time(), fc.time());
    EXPECT_EQ(fa.server_time_us(), fc.server_time_us());
    MotionFrame da, dc;
    ASSERT_TRUE(wire::decodeFrame(fa, &da));
    ASSERT_TRUE(wire::decodeFrame(fc, scene.anchors(), &dc));
    EXPECT_FALSE(wire::decodeFrame(fc, &dc)) << "a compact frame decoded without the anchors";
  }
  EXPECT_EQ(c.encodingsSeen.load(), 2u) << "two formats in a round: two serialisations, not three";
}

TEST(FrameScheduler, DeltaStreamsThatSentTheSameRoundShareOneDelta) {
  // Two delta streams at one rate and one at half of it: after their first rounds, the two
  // at one rate send the same rounds before each, so they get the same body; the slower one
  // gets a delta against its own last rounds. Every frame is against the two its stream sent
  // before it, and decodes on them.
  const RandomScene scene;
  server::FrameScheduler scheduler(scene.controller, scene.anchors(), scene.grid());
  CountingSink a, b, slow;
  for (CountingSink* s : {&a, &b, &slow}) {
    s->keep = true;
    s->format.encoding = v1::FRAME_ENCODING_COMPACT_DELTA;
  }
  scheduler.set(&a, 100.0);
  scheduler.set(&b, 100.0);
  scheduler.set(&slow, 50.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  scheduler.stop();
  auto body = [](const std::string& m) {
    size_t at = 1;
    while (at < m.size() && (static_cast<uint8_t>(m[at]) & 0x80)) ++at;
    return m.substr(at + 1);
  };
  std::map<uint64_t, std::string> bodyOfA;  // by round
  for (CountingSink* s : {&a, &b, &slow}) {
    ASSERT_GE(s->messages.size(), 5u);
    wire::FrameDecoder decoder(scene.anchors());
    uint64_t before = 0, beforeThat = 0;
    size_t deltas = 0;
    for (const std::string& m : s->messages) {
      v1::MotionFrame f;
      ASSERT_TRUE(f.ParseFromString(m));
      EXPECT_EQ(f.base_frame_id(), before);
      EXPECT_EQ(f.prior_frame_id(), beforeThat);
      EXPECT_FALSE(f.compact_delta().empty());
      deltas += before != 0;
      beforeThat = before;
      before = f.frame_id();
      MotionFrame decoded;
      std::string error;
      ASSERT_TRUE(decoder.decode(f, &decoded, &error)) << error;
      if (s == &a) bodyOfA[f.frame_id()] = body(m);
    }
    EXPECT_EQ(deltas + 1, s->messages.size()) << "only a stream's first frame is a key frame";
  }
  size_t shared = 0;
  for (const std::string& m : b.messages) {
    v1::MotionFrame f;
    ASSERT_TRUE(f.ParseFromString(m));
    auto it = bodyOfA.find(f.frame_id());
    shared += it != bodyOfA.end() && it->second == body(m);
  }
  EXPECT_GE(shared + 3, b.messages.size()) << "streams that sent the same rounds got different bytes";
}
