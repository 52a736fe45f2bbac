// The client session against a real mhg-server on loopback: download, stream, state watch,
// commands, and reconnecting when the server goes away and comes back.
#include "mhg/net/session.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "../support/server_process.h"
#include "mhg/hierarchy/clock.h"

using namespace mhg;

namespace {

std::vector<std::string> sceneArgs() {
  return {"--scene", "robot_arm",   "--gaussians", "3000",    "--sh-degree",
          "1",       "--fit-steps", "300",         "--cache", MHG_TEST_CACHE_DIR};
}

net::SessionOptions options(const std::string& address) {
  net::SessionOptions o;
  o.address = address;
  o.client = "session-test";
  o.rateHz = 60;
  o.backoffInitial = 0.1;
  o.backoffMax = 0.5;
  return o;
}

}  // namespace

TEST(ClientSession, DownloadsStreamsAndSendsCommands) {
  test::ServerProcess server(sceneArgs());
  net::ClientSession session(options(server.address()));
  ASSERT_TRUE(session.waitLive(60)) << session.status().message;
  const auto scene = session.scene();
  ASSERT_TRUE(scene);
  EXPECT_EQ(scene->name, "robot_arm");
  EXPECT_EQ(scene->cloud.size(), 3000u);
  EXPECT_EQ(scene->cloud.shDegree, 1);
  EXPECT_GT(scene->tree.size(), 2);
  EXPECT_DOUBLE_EQ(session.status().progress, 1.0);

  // Frames arrive at about the subscribed rate, one transform per node.
  uint64_t counter = 0;
  ASSERT_TRUE(session.waitFrame(0, 5));
  MotionFrame frame;
  ASSERT_TRUE(session.latestFrame(&frame, &counter));
  EXPECT_EQ(static_cast<int>(frame.nodes.size()), scene->tree.size());
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  const net::StreamStats stats = session.stats();
  EXPECT_GT(stats.fps, 30.0);
  EXPECT_GT(stats.bytesPerSecond, 30.0 * 7 * 4 * scene->tree.size());
  EXPECT_GE(stats.latencyMs, 0.0);

  // A command's new version shows up in the watched state and in the frames.
  const CommandResult r = session.send(FreezeCommand{1, FreezeMode::Rest});
  ASSERT_TRUE(r.ok) << r.error;
  for (int i = 0; i < 100 && (!session.state() || session.state()->version < r.version); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(session.state());
  EXPECT_EQ(session.state()->version, r.version);
  EXPECT_EQ(session.state()->nodes.at(1).freeze, FreezeMode::Rest);
  for (int i = 0; i < 100 && frame.version < r.version; ++i) {
    session.waitFrame(counter, 1);
    session.latestFrame(&frame, &counter);
  }
  EXPECT_GE(frame.version, r.version);

  // A bad command is refused with the server's message and changes nothing.
  const CommandResult bad = session.send(FreezeCommand{999, FreezeMode::Rest});
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error.find("999"), std::string::npos) << bad.error;
  const CommandResult reset = session.send(ResetCommand{});
  ASSERT_TRUE(reset.ok) << reset.error;
  EXPECT_EQ(reset.version, r.version + 1);
}

TEST(ClientSession, EditsByAnotherClientShowUpLive) {
  test::ServerProcess server(sceneArgs());
  net::SessionOptions a = options(server.address()), b = options(server.address());
  a.client = "viewer";
  b.client = "editor";
  net::ClientSession viewer(a), editor(b);
  ASSERT_TRUE(viewer.waitLive(60)) << viewer.status().message;
  ASSERT_TRUE(editor.waitLive(60)) << editor.status().message;
  const CommandResult r = editor.send(OffsetCommand{2, Vec3(0, 0, 0.5), std::nullopt, std::nullopt});
  ASSERT_TRUE(r.ok) << r.error;
  const CommandResult sel = editor.send(SelectCommand{"editor", 2, 2});
  ASSERT_TRUE(sel.ok) << sel.error;
  for (int i = 0; i < 100 && (!viewer.state() || viewer.state()->version < sel.version); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(viewer.state());
  EXPECT_EQ(viewer.state()->version, sel.version);
  EXPECT_DOUBLE_EQ(viewer.state()->nodes.at(2).offsetRot.z(), 0.5);
  ASSERT_EQ(viewer.state()->selections.size(), 1u);
  EXPECT_EQ(viewer.state()->selections[0].client, "editor");
  // And the viewer's frames are computed with the edit.
  MotionFrame frame;
  uint64_t counter = 0;
  for (int i = 0; i < 100 && frame.version < sel.version; ++i) {
    viewer.waitFrame(counter, 1);
    viewer.latestFrame(&frame, &counter);
  }
  EXPECT_GE(frame.version, sel.version);
}

TEST(ClientSession, ReportsAnAbsentServerAndReconnectsWhenItComesBack) {
  // Learn a free port from a first server, stop it, and start the session against nothing.
  std::string address;
  {
    test::ServerProcess first(sceneArgs());
    address = first.address();
    first.stop();
  }
  net::ClientSession session(options(address));
  for (int i = 0; i < 100 && session.status().link != net::Link::Offline; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  net::SessionStatus st = session.status();
  EXPECT_EQ(st.link, net::Link::Offline);
  EXPECT_NE(st.message.find("cannot reach mhg-server at " + address), std::string::npos) << st.message;
  EXPECT_FALSE(session.send(ResetCommand{}).ok);

  {
    test::ServerProcess server(sceneArgs(), 240.0, address);
    ASSERT_TRUE(session.waitLive(30)) << session.status().message;
    EXPECT_EQ(session.sceneGeneration(), 1u);
    uint64_t counter = 0;
    ASSERT_TRUE(session.waitFrame(0, 5));
    session.latestFrame(nullptr, &counter);
    server.stop();
    for (int i = 0; i < 200 && session.status().link == net::Link::Live; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    st = session.status();
    EXPECT_NE(st.link, net::Link::Live);
  }
  // Back again on the same address with the same scene: live again, no second download.
  test::ServerProcess again(sceneArgs(), 240.0, address);
  ASSERT_TRUE(session.waitLive(30)) << session.status().message;
  EXPECT_EQ(session.sceneGeneration(), 1u);
  uint64_t before = 0;
  session.latestFrame(nullptr, &before);
  EXPECT_TRUE(session.waitFrame(before, 5));
  EXPECT_TRUE(session.send(ResetCommand{}).ok);
}

TEST(ClientSession, PullsTheFrameAtAChosenTimeOnTheStateClock) {
  test::ServerProcess server(sceneArgs());
  net::SessionOptions o = options(server.address());
  o.rateHz = 0;  // pull only: no pushed frames
  net::ClientSession session(o);
  ASSERT_TRUE(session.waitLive(60)) << session.status().message;
  for (int i = 0; i < 100 && !session.state(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(session.state());

  // Each pull is answered with the frame at that time, and nothing else arrives.
  MotionFrame frame;
  for (double t : {0.125, 0.5, 0.875}) {
    ASSERT_TRUE(session.pull(t, 1.0, &frame)) << t;
    EXPECT_DOUBLE_EQ(frame.time, t);
    EXPECT_EQ(static_cast<int>(frame.nodes.size()), session.scene()->tree.size());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(session.stats().frames, 3u);

  // The state's clock: paused after a seek it stays; playing it advances at speed / duration.
  const double duration = session.scene()->duration;
  ASSERT_TRUE(session.send(PlaybackCommand{PlaybackCommand::Kind::Pause, 0}).ok);
  const CommandResult seek = session.send(PlaybackCommand{PlaybackCommand::Kind::Seek, 0.25});
  ASSERT_TRUE(seek.ok) << seek.error;
  for (int i = 0; i < 100 && session.state()->version < seek.version; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_NEAR(*session.sceneTimeAt(steadySeconds() + 5.0), 0.25, 1e-12);
  const CommandResult play = session.send(PlaybackCommand{PlaybackCommand::Kind::Play, 0});
  ASSERT_TRUE(play.ok);
  const double playedAt = steadySeconds();
  for (int i = 0; i < 100 && session.state()->version < play.version; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const double ahead = 0.1 * duration;  // a display time 10% of the scene ahead
  const double predicted = *session.sceneTimeAt(steadySeconds() + ahead) - *session.sceneTimeAt(steadySeconds());
  EXPECT_NEAR(predicted, 0.1, 1e-3);
  // Anchored within a loopback round trip of when the play was sent.
  EXPECT_NEAR(*session.sceneTimeAt(playedAt), 0.25, 0.01 / duration);

  // Pulls outside [0, 1] are clamped; a session without a server pulls nothing.
  ASSERT_TRUE(session.pull(1.5, 1.0, &frame));
  EXPECT_DOUBLE_EQ(frame.time, 1.0);
  server.stop();
  for (int i = 0; i < 100 && session.status().link == net::Link::Live; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(session.pull(0.5, 0.1, &frame));
}

TEST(ClientSession, CompactFramesCarryTheMotionInAThirdOfTheBytes) {
  test::ServerProcess server(sceneArgs());
  net::SessionOptions o = options(server.address());
  net::SessionOptions c = o;
  c.compactFrames = true;
  net::ClientSession floats(o), compact(c);
  ASSERT_TRUE(floats.waitLive(60)) << floats.status().message;
  ASSERT_TRUE(compact.waitLive(60)) << compact.status().message;
  ASSERT_TRUE(compact.waitFrame(0, 5));
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  // 60 frames a second of 7 nodes: 28 bytes a node as floats, 10 plus a 24-byte box compact.
  EXPECT_LT(compact.stats().bytesPerSecond, 0.6 * floats.stats().bytesPerSecond);
  EXPECT_GT(compact.stats().fps, 30.0);
  // Pulled frames at one time agree within the encoding's bounds.
  for (double t : {0.1, 0.45, 0.8}) {
    MotionFrame a, b;
    ASSERT_TRUE(floats.pull(t, 1.0, &a));
    ASSERT_TRUE(compact.pull(t, 1.0, &b));
    ASSERT_EQ(a.nodes.size(), b.nodes.size());
    for (size_t n = 0; n < a.nodes.size(); ++n) {
      const Vec3 anchor = compact.scene()->tree.node(static_cast<int>(n)).anchor;
      EXPECT_LT(a.nodes[n].global.q.angularDistance(b.nodes[n].global.q), 5e-3) << n;
      EXPECT_LT((a.nodes[n].global.apply(anchor) - b.nodes[n].global.apply(anchor)).norm(), 1e-3) << n;
    }
  }
}

TEST(ClientSession, DeltaFramesCarryTheMotionInFewerBytesThanCompactOnes) {
  test::ServerProcess server(sceneArgs());
  net::SessionOptions c = options(server.address());
  c.compactFrames = true;
  net::SessionOptions d = c;
  d.deltaFrames = true;
  net::ClientSession compact(c), deltas(d);
  ASSERT_TRUE(compact.waitLive(60)) << compact.status().message;
  ASSERT_TRUE(deltas.waitLive(60)) << deltas.status().message;
  ASSERT_TRUE(deltas.waitFrame(0, 5));
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  // Every frame decodes on the one before it (a delta that did not would end the stream).
  EXPECT_GT(deltas.stats().fps, 30.0);
  EXPECT_EQ(deltas.status().link, net::Link::Live);
  EXPECT_LT(deltas.stats().bytesPerSecond, compact.stats().bytesPerSecond);
  RecordProperty("delta_to_compact_bytes",
                 std::to_string(deltas.stats().bytesPerSecond / compact.stats().bytesPerSecond));
  // The pushed frame agrees with the compact one of the same time within their bounds.
  MotionFrame pushed;
  uint64_t counter = 0;
  ASSERT_TRUE(deltas.latestFrame(&pushed, &counter));
  MotionFrame pulled;
  ASSERT_TRUE(compact.pull(pushed.time, 1.0, &pulled));
  ASSERT_EQ(pushed.nodes.size(), pulled.nodes.size());
  for (size_t n = 0; n < pushed.nodes.size(); ++n) {
    const Vec3 anchor = deltas.scene()->tree.node(static_cast<int>(n)).anchor;
    EXPECT_LT(pushed.nodes[n].global.q.angularDistance(pulled.nodes[n].global.q), 1e-2) << n;
    EXPECT_LT((pushed.nodes[n].global.apply(anchor) - pulled.nodes[n].global.apply(anchor)).norm(), 1e-3) << n;
  }
}

// A viewer and a command-only client in one process (a tool beside its viewer, the soak's
// editor) both keep their connections and every command is accepted. (mhg_soak_bench saw
// the editor's commands reset when the sessions shared one connection with unlimited pings
// without data; each session now has a connection of its own.)
TEST(ClientSession, AViewerAndACommandOnlyClientKeepTheirConnections) {
  test::ServerProcess server(sceneArgs());
  net::SessionOptions o;
  o.address = server.address();
  net::ClientSession viewer(o);
  o.rateHz = 0.0;
  net::ClientSession editor(o);
  ASSERT_TRUE(viewer.waitLive(60)) << viewer.status().message;
  ASSERT_TRUE(editor.waitLive(60)) << editor.status().message;
  int accepted = 0;
  std::string last;
  for (int i = 0; i < 60; ++i) {
    const CommandResult r = editor.send(FreezeCommand{1 + i % 3, i % 2 ? FreezeMode::Rest : FreezeMode::None});
    accepted += r.ok;
    if (!r.ok) last = r.error;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(accepted, 60) << last;
  EXPECT_EQ(editor.status().link, net::Link::Live) << editor.status().message;
  EXPECT_EQ(viewer.status().link, net::Link::Live) << viewer.status().message;
  EXPECT_GT(viewer.stats().fps, 30.0);
}
