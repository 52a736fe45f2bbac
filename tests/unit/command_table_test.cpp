// The command table is the one definition of every command: each verb parses, prints back to
// the same words, crosses the wire unchanged, and is refused with one message wherever a
// value is out of range.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "../support/command_samples.h"
#include "mhg/control/command_text.h"
#include "mhg/wire/commands.h"

using namespace mhg;

namespace {

Command parse(const std::string& line) { return parseCommand(splitWords(line), "table-test"); }

// The command through its own request message and back.
wire::DecodedCommand throughTheWire(const Command& command) {
  return std::visit(
      [&](const auto& c) -> wire::DecodedCommand {
        using T = std::decay_t<decltype(c)>;
#define MHG_ROUND_TRIP(C, Rpc)               \
  if constexpr (std::is_same_v<T, C>) {      \
    v1::Rpc##Request request;                \
    wire::encodeCommand(command, &request);  \
    return wire::decodeCommand(request);     \
  } else
        MHG_COMMAND_RPCS(MHG_ROUND_TRIP)
#undef MHG_ROUND_TRIP
        return std::string("no RPC");
      },
      command);
}

}  // namespace

TEST(CommandTable, EveryVerbHasASample) {
  std::set<std::string> sampled;
  for (const std::string& line : test::commandSamples()) sampled.insert(splitWords(line).front());
  for (const Verb& v : verbs()) EXPECT_TRUE(sampled.count(v.name)) << v.name << " has no line in command_samples.h";
}

TEST(CommandTable, TextParsesAndPrintsBackToTheSameWords) {
  for (const std::string& line : test::commandSamples()) {
    const Command c = parse(line);
    EXPECT_STREQ(verbFor(c).name, splitWords(line).front().c_str()) << line;
    const std::string printed = commandText(c);
    EXPECT_EQ(commandText(parse(printed)), printed) << line;
    EXPECT_EQ(validate(c), "") << line;
  }
  // Defaults are written out where the grammar needs them, left out where it does not.
  EXPECT_EQ(commandText(parse("freeze 3")), "freeze 3 --mode rest");
  EXPECT_EQ(commandText(parse("reset")), "reset");
  EXPECT_EQ(commandText(parse("select --layer 1")), "select --layer 1");
  EXPECT_EQ(commandText(parse("seek 0.25")), "seek 0.25");
  // Numbers survive exactly.
  const double third = 1.0 / 3.0;
  EXPECT_EQ(std::get<ScaleCommand>(parse(commandText(ScaleCommand{1, third, std::nullopt}))).rot, third);
}

TEST(CommandTable, EveryCommandCrossesTheWireUnchanged) {
  for (const std::string& line : test::commandSamples()) {
    const Command c = parse(line);
    const wire::DecodedCommand back = throughTheWire(c);
    ASSERT_TRUE(std::holds_alternative<Command>(back)) << line << ": " << std::get<std::string>(back);
    EXPECT_EQ(commandText(std::get<Command>(back)), commandText(c)) << line;
  }
}

TEST(CommandTable, MalformedRequestsAreNamed) {
  v1::FreezeRequest freeze;
  freeze.set_node(1);  // no mode
  EXPECT_EQ(std::get<std::string>(wire::decodeCommand(freeze)), "freeze mode must be none, rest or hold");
  EXPECT_EQ(std::get<std::string>(wire::decodeCommand(v1::PlaybackRequest())),
            "playback needs one of play, pause, seek, speed, loop");
  EXPECT_EQ(std::get<std::string>(wire::decodeCommand(v1::InfoRequest())), "InfoRequest is not a command");
  // An offset without a field decodes, and validation says what it needs, as for text.
  v1::OffsetRequest offset;
  offset.set_node(1);
  const auto decoded = wire::decodeCommand(offset);
  ASSERT_TRUE(std::holds_alternative<Command>(decoded));
  EXPECT_EQ(validate(std::get<Command>(decoded)), "offset needs rot, pivot or trans");
  try {
    parse("offset 1");
    FAIL() << "accepted an offset without a field";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "offset needs rot, pivot or trans");
  }
}

TEST(CommandTable, NonFiniteAndOutOfRangeValuesAreRefusedWithOneMessage) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const SceneLimits scene{6, 4, 1.0};
  const std::vector<std::pair<std::string, Command>> cases = {
      {"timewarp 1 --speed nan", TimeWarpCommand{1, nan, std::nullopt, std::nullopt}},
      {"offset 1 --rot inf,0,0", OffsetCommand{1, Vec3(std::numeric_limits<double>::infinity(), 0, 0), {}, {}}},
      {"scale 1 --trans 11", ScaleCommand{1, std::nullopt, 11.0}},
      {"seek 2", PlaybackCommand{PlaybackCommand::Kind::Seek, 2.0}},
      {"speed -nan", PlaybackCommand{PlaybackCommand::Kind::Speed, -nan}},
  };
  for (const auto& [line, command] : cases) {
    std::string textError;
    try {
      parse(line);
    } catch (const std::invalid_argument& e) {
      textError = e.what();
    }
    const wire::DecodedCommand decoded = throughTheWire(command);
    ASSERT_TRUE(std::holds_alternative<Command>(decoded)) << line;
    const std::string serverError = validate(std::get<Command>(decoded), &scene);
    EXPECT_FALSE(textError.empty()) << line;
    EXPECT_EQ(textError, serverError) << line;
  }
  EXPECT_EQ(validate(TimeWarpCommand{1, nan, std::nullopt, std::nullopt}), "time-warp speed must be finite");
  // What only the scene can tell.
  EXPECT_EQ(validate(FreezeCommand{9, FreezeMode::Rest}), "");
  EXPECT_EQ(validate(FreezeCommand{9, FreezeMode::Rest}, &scene), "unknown node 9 (the scene has nodes 0..5)");
  EXPECT_EQ(validate(OffsetCommand{1, {}, {}, Vec3(0, 0, 150)}, &scene),
            "offset trans has length 150.000000 above 100.000000");
}

TEST(CommandTable, UsageComesFromTheFields) {
  EXPECT_EQ(usage(*findVerb("freeze")), "freeze N [--mode MODE]");
  EXPECT_EQ(usage(*findVerb("unfreeze")), "unfreeze N");
  EXPECT_EQ(usage(*findVerb("select")), "select --layer L [--node N]");
  EXPECT_EQ(usage(*findVerb("timewarp")), "timewarp N [--speed S] [--delay D] [--hold T] [--release]");
  EXPECT_EQ(usage(*findVerb("reset")), "reset [N]");
  EXPECT_EQ(usage(*findVerb("offset")), "offset N [--rot x,y,z] [--pivot x,y,z] [--trans x,y,z]");
  EXPECT_EQ(usage(*findVerb("scale")), "scale N [--rot S] [--trans S]");
  EXPECT_EQ(usage(*findVerb("seek")), "seek T");
  EXPECT_EQ(usage(*findVerb("play")), "play");
}
