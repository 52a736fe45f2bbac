// Commands in mhg-ctl's words, as command scripts write them.
#include <gtest/gtest.h>

#include "mhg/control/command_text.h"

using namespace mhg;

namespace {
Command parse(const std::string& line) { return parseCommand(splitWords(line), "me"); }

std::string error(const std::string& line) {
  try {
    parse(line);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(CommandText, ParsesEveryCommand) {
  const auto sel = std::get<SelectCommand>(parse("select --layer 2 --node 5"));
  EXPECT_EQ(sel.client, "me");
  EXPECT_EQ(sel.layer, 2);
  EXPECT_EQ(sel.node, 5);
  EXPECT_EQ(std::get<SelectCommand>(parse("select --layer 1")).node, -1);
  EXPECT_EQ(std::get<FreezeCommand>(parse("freeze 3")).mode, FreezeMode::Rest);
  EXPECT_EQ(std::get<FreezeCommand>(parse("freeze 3 --mode hold")).mode, FreezeMode::Hold);
  EXPECT_EQ(std::get<FreezeCommand>(parse("unfreeze 3")).mode, FreezeMode::None);
  const auto off = std::get<OffsetCommand>(parse("offset 2 --rot 0,0,0.5 --trans 1,-2,3e-1"));
  EXPECT_EQ(off.node, 2);
  ASSERT_TRUE(off.rot && off.trans);
  EXPECT_FALSE(off.pivot);
  EXPECT_DOUBLE_EQ(off.rot->z(), 0.5);
  EXPECT_DOUBLE_EQ(off.trans->z(), 0.3);
  const auto sc = std::get<ScaleCommand>(parse("scale 1 --rot 1.5"));
  EXPECT_DOUBLE_EQ(*sc.rot, 1.5);
  EXPECT_FALSE(sc.trans);
  const auto tw = std::get<TimeWarpCommand>(parse("timewarp 4 --speed 0.5 --delay 0.1 --release"));
  EXPECT_DOUBLE_EQ(*tw.speed, 0.5);
  EXPECT_DOUBLE_EQ(*tw.delay, 0.1);
  EXPECT_TRUE(tw.releaseHold);
  EXPECT_EQ(std::get<ResetCommand>(parse("reset")).node, -1);
  EXPECT_EQ(std::get<ResetCommand>(parse("reset 3")).node, 3);
  using K = PlaybackCommand::Kind;
  EXPECT_EQ(std::get<PlaybackCommand>(parse("pause")).kind, K::Pause);
  EXPECT_DOUBLE_EQ(std::get<PlaybackCommand>(parse("seek 0.25")).value, 0.25);
  EXPECT_DOUBLE_EQ(std::get<PlaybackCommand>(parse("speed -1")).value, -1.0);
  EXPECT_DOUBLE_EQ(std::get<PlaybackCommand>(parse("once")).value, 0.0);
}

TEST(CommandText, NamesWhatIsWrong) {
  EXPECT_EQ(error("spin 1"), "unknown command 'spin'");
  EXPECT_EQ(error("freeze"), "freeze: expected a node id");
  EXPECT_EQ(error("freeze x"), "node: 'x' is not a number");
  EXPECT_EQ(error("freeze 1.5"), "node: '1.5' is not an integer");
  EXPECT_EQ(error("freeze 1 --mode sleep"), "freeze: --mode must be rest or hold, not 'sleep'");
  EXPECT_EQ(error("offset 1 --rot 1,2"), "--rot: '1,2' is not x,y,z");
  EXPECT_EQ(error("offset 1 --spin 1,2,3"), "offset: unknown option --spin");
  EXPECT_EQ(error("scale 1 --rot"), "scale: --rot needs a value");
  // Non-finite numbers are refused by the one validation, with the server's message.
  EXPECT_EQ(error("scale 1 --rot nan"), "scale rot must be finite");
  EXPECT_EQ(error("select --node 1"), "select: --layer is required");
  EXPECT_EQ(error("play now"), "play: expected no arguments");
  EXPECT_EQ(error(""), "empty command");
}
