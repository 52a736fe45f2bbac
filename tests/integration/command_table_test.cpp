// Every command of the table end to end: text -> parse -> encode -> a real mhg-server ->
// decode -> the control state, which shows the command's effect, and back to the same text.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "../support/command_samples.h"
#include "../support/server_process.h"
#include "mhg/control/command_text.h"
#include "mhg/net/session.h"

using namespace mhg;

namespace {

constexpr const char* kClient = "table-walk";

// What `command` should have left in the state the server sends back.
void expectApplied(const Command& command, const ControlState& s, double wall, double duration) {
  std::visit(
      [&](const auto& c) {
        using T = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<T, SelectCommand>) {
          bool found = false;
          for (const Selection& sel : s.selections)
            if (sel.client == kClient) {
              found = true;
              EXPECT_EQ(sel.layer, c.layer);
              EXPECT_EQ(sel.node, c.node);
            }
          EXPECT_TRUE(found);
        } else if constexpr (std::is_same_v<T, FreezeCommand>) {
          EXPECT_EQ(s.nodes[c.node].freeze, c.mode);
        } else if constexpr (std::is_same_v<T, OffsetCommand>) {
          const NodeControls& n = s.nodes[c.node];
          if (c.rot) EXPECT_TRUE(n.offsetRot.isApprox(*c.rot));
          if (c.pivot) EXPECT_TRUE(n.offsetPivot.isApprox(*c.pivot));
          if (c.trans) EXPECT_TRUE(n.offsetTrans.isApprox(*c.trans));
        } else if constexpr (std::is_same_v<T, ScaleCommand>) {
          if (c.rot) EXPECT_DOUBLE_EQ(s.nodes[c.node].scaleRot, *c.rot);
          if (c.trans) EXPECT_DOUBLE_EQ(s.nodes[c.node].scaleTrans, *c.trans);
        } else if constexpr (std::is_same_v<T, TimeWarpCommand>) {
          const TimeWarp& w = s.nodes[c.node].warp;
          if (c.speed) EXPECT_DOUBLE_EQ(w.speed, *c.speed);
          if (c.delay) EXPECT_DOUBLE_EQ(w.delay, *c.delay);
          if (c.hold) EXPECT_EQ(w.hold, c.hold);
          if (c.releaseHold) EXPECT_FALSE(w.hold);
        } else if constexpr (std::is_same_v<T, ResetCommand>) {
          for (size_t n = 0; n < s.nodes.size(); ++n)
            if (c.node == -1 || static_cast<int>(n) == c.node) EXPECT_TRUE(s.nodes[n].isDefault()) << n;
        } else if constexpr (std::is_same_v<T, PlaybackCommand>) {
          using K = PlaybackCommand::Kind;
          switch (c.kind) {
            case K::Play: EXPECT_TRUE(s.playback.playing); break;
            case K::Pause: EXPECT_FALSE(s.playback.playing); break;
            case K::Seek: EXPECT_NEAR(playbackTime(s.playback, wall, duration), c.value, 1e-9); break;
            case K::Speed: EXPECT_DOUBLE_EQ(s.playback.speed, c.value); break;
            case K::Loop: EXPECT_EQ(s.playback.loop, c.value != 0.0); break;
          }
        }
      },
      command);
}

}  // namespace

TEST(CommandTable, EveryCommandWalksFromTextThroughTheServerToTheState) {
  test::ServerProcess server({"--scene", "robot_arm", "--gaussians", "2000", "--sh-degree", "0", "--fit-steps", "300",
                              "--cache", MHG_TEST_CACHE_DIR});
  net::SessionOptions o;
  o.address = server.address();
  o.client = kClient;
  net::ClientSession session(o);
  ASSERT_TRUE(session.waitLive(60)) << session.status().message;
  const double duration = session.scene()->duration;

  for (const std::string& line : test::commandSamples()) {
    SCOPED_TRACE(line);
    const Command command = parseCommand(splitWords(line), kClient);
    const CommandResult r = session.send(command);
    ASSERT_TRUE(r.ok) << r.error;
    std::optional<ControlState> state;
    for (int i = 0; i < 250; ++i) {
      state = session.state();
      if (state && state->version >= r.version) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_TRUE(state && state->version >= r.version) << "the state watch never showed version " << r.version;
    // The session anchors a received playback clock at its own wall clock.
    const double wall = state->playback.anchorWall;
    expectApplied(command, *state, wall, duration);
    EXPECT_EQ(commandText(parseCommand(commandWords(command), kClient)), commandText(command));
  }
  // A bad value is refused with the message text parsing gives, and changes nothing.
  const uint64_t before = session.state()->version;
  const CommandResult bad = session.send(TimeWarpCommand{1, std::nan(""), std::nullopt, std::nullopt});
  EXPECT_FALSE(bad.ok);
  EXPECT_EQ(bad.error, "time-warp speed must be finite");
  EXPECT_EQ(session.state()->version, before);
}
