#pragma once
// The editing commands of paper Sec. 3.5 plus playback, as plain values, and the one
// description of their fields. Each command lists its fields once, in `describe`; parsing and
// printing text, encoding and decoding the wire, validation and --help are visitors over
// these lists (command_table.h, command_text.h, mhg/wire/commands.h), so a new field is one
// line here.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <variant>

#include "mhg/hierarchy/controls.h"

namespace mhg {

struct SelectCommand {
  std::string client;
  int layer = 0;
  int node = -1;
};
struct FreezeCommand {
  int node = 0;
  FreezeMode mode = FreezeMode::Rest;  // None unfreezes
};
struct OffsetCommand {
  int node = 0;
  std::optional<Vec3> rot, pivot, trans;  // unset fields keep their value
};
struct ScaleCommand {
  int node = 0;
  std::optional<double> rot, trans;
};
struct TimeWarpCommand {
  int node = 0;
  std::optional<double> speed, delay, hold;
  bool releaseHold = false;
};
struct ResetCommand {
  int node = -1;  // -1: every node
};
struct PlaybackCommand {
  enum class Kind { Play, Pause, Seek, Speed, Loop } kind = Kind::Play;
  double value = 0.0;  // seek time, speed, or loop (non-zero) / once (zero)
};

using Command = std::variant<SelectCommand, FreezeCommand, OffsetCommand, ScaleCommand, TimeWarpCommand,
                             ResetCommand, PlaybackCommand>;

// What a server answers to a command.
struct CommandResult {
  bool ok = false;
  uint64_t version = 0;  // the new version, or the unchanged one when rejected
  std::string error;     // why it was rejected
};

// One field of a command. Its name is the word in text (--name, or a positional word) and the
// field of the wire message (unless `wire` names another); `label` names it in messages.
struct Field {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  const char* name = "";
  const char* label = "";
  const char* help = "";
  double lo = -kInf, hi = kInf;  // accepted values (a vector: its length at most hi)
  bool extents = false;          // lo and hi count scene extents (checked where the scene is known)
  bool positional = false;       // text: a positional word ("freeze 3") instead of --name
  bool required = false;         // text: must be written
  const char* metavar = "X";     // text: in usage lines
  const char* noun = "";         // text: what a positional word is ("node id")
  const char* wire = nullptr;    // the wire field, where it is not `name`

  const char* wireName() const { return wire ? wire : name; }
};

// Accepted ranges of the fields below; anything outside (or non-finite) is rejected whole.
struct ControlLimits {
  static constexpr double kMaxRotation = 6.283185307179586;  // |offset rot| <= 2 pi
  static constexpr double kMaxScale = 10.0;                   // |scale| <= 10
  static constexpr double kMaxSpeed = 10.0;                   // |speed| <= 10 (node and playback)
  static constexpr double kMaxDelay = 10.0;                   // |delay| <= 10 scene durations
  static constexpr double kMaxExtentFactor = 100.0;           // |pivot|, |trans| <= 100 scene extents
  static constexpr size_t kMaxClientName = 128;
};

// The fields of each command, in order. A visitor V has:
//   node(int&, Field)      a node id (-1 allowed where lo is -1: "none" or "every node")
//   layer(int&, Field)     a layer of the scene
//   client(std::string&, Field)   the sender's name (from the session, not written in text)
//   choice(FreezeMode&, Field, names)   one of `names`, in the enum's order
//   number(std::optional<double>&, Field), vector(std::optional<Vec3>&, Field), flag(bool&, Field)
//   oneOf(PlaybackCommand&, alternatives): exactly one action, with or without a number
//   needsOne(Field list) after the fields: at least one of the optional ones must be set
namespace fields {
using K = PlaybackCommand::Kind;
using L = ControlLimits;
inline const Field kNode{.name = "node", .label = "node", .help = "node id", .lo = 0, .positional = true,
                         .required = true, .metavar = "N", .noun = "node id"};
inline const Field kFreezeMode{.name = "mode", .label = "freeze mode",
                               .help = "rest (identity) or hold (keep the current value)", .metavar = "MODE"};
inline const char* const kFreezeModes[] = {"none", "rest", "hold"};  // FreezeMode's order

// A playback action: `number` ones take a value (seek time, speed), the others none.
struct Action {
  PlaybackCommand::Kind kind;
  Field field;
  bool number;
};
inline const Action kPlaybackActions[] = {
    {K::Play, {.name = "play", .label = "play", .help = "play"}, false},
    {K::Pause, {.name = "pause", .label = "pause", .help = "pause"}, false},
    {K::Seek,
     {.name = "seek", .label = "seek time", .help = "scene time in [0, 1]", .lo = 0.0, .hi = 1.0, .positional = true,
      .required = true, .metavar = "T", .noun = "scene time"},
     true},
    {K::Speed,
     {.name = "speed", .label = "playback speed", .help = "speed (1: real time)", .lo = -L::kMaxSpeed,
      .hi = L::kMaxSpeed, .positional = true, .required = true, .metavar = "S", .noun = "speed"},
     true},
    {K::Loop, {.name = "loop", .label = "loop flag", .help = "true: loop, false: play once"}, false},
};
}  // namespace fields

template <class V>
void describe(SelectCommand& c, V& v) {
  using L = ControlLimits;
  v.client(c.client, {.name = "client", .label = "client name", .help = "client name under which the selection is made",
                      .lo = 1, .hi = static_cast<double>(L::kMaxClientName)});
  v.layer(c.layer, {.name = "layer", .label = "layer", .help = "layer", .lo = 0, .required = true, .metavar = "L"});
  v.node(c.node, {.name = "node", .label = "node", .help = "node on that layer (-1: none)", .lo = -1, .metavar = "N"});
}

template <class V>
void describe(FreezeCommand& c, V& v) {
  v.node(c.node, fields::kNode);
  v.choice(c.mode, fields::kFreezeMode, fields::kFreezeModes);
}

template <class V>
void describe(OffsetCommand& c, V& v) {
  using L = ControlLimits;
  v.node(c.node, fields::kNode);
  v.vector(c.rot, {.name = "rot", .label = "offset rot", .help = "axis-angle rotation x,y,z in radians",
                   .hi = L::kMaxRotation, .metavar = "x,y,z"});
  v.vector(c.pivot, {.name = "pivot", .label = "offset pivot", .help = "rotation-centre offset x,y,z",
                     .hi = L::kMaxExtentFactor, .extents = true, .metavar = "x,y,z"});
  v.vector(c.trans, {.name = "trans", .label = "offset trans", .help = "translation offset x,y,z",
                     .hi = L::kMaxExtentFactor, .extents = true, .metavar = "x,y,z"});
  v.needsOne("offset");
}

template <class V>
void describe(ScaleCommand& c, V& v) {
  using L = ControlLimits;
  v.node(c.node, fields::kNode);
  v.number(c.rot, {.name = "rot", .label = "scale rot", .help = "rotation scale (0: none, 1: as learned)",
                   .lo = -L::kMaxScale, .hi = L::kMaxScale, .metavar = "S"});
  v.number(c.trans, {.name = "trans", .label = "scale trans", .help = "translation scale", .lo = -L::kMaxScale,
                     .hi = L::kMaxScale, .metavar = "S"});
  v.needsOne("scale");
}

template <class V>
void describe(TimeWarpCommand& c, V& v) {
  using L = ControlLimits;
  v.node(c.node, fields::kNode);
  v.number(c.speed, {.name = "speed", .label = "time-warp speed", .help = "node speed", .lo = -L::kMaxSpeed,
                     .hi = L::kMaxSpeed, .metavar = "S"});
  v.number(c.delay, {.name = "delay", .label = "time-warp delay", .help = "node delay (scene time)",
                     .lo = -L::kMaxDelay, .hi = L::kMaxDelay, .metavar = "D"});
  v.number(c.hold, {.name = "hold", .label = "time-warp hold", .help = "fix node time at T in [0, 1]", .lo = 0.0,
                    .hi = 1.0, .metavar = "T"});
  v.flag(c.releaseHold, {.name = "release", .label = "time-warp release", .help = "stop holding node time",
                         .wire = "release_hold"});
  v.needsOne("time-warp");
}

template <class V>
void describe(ResetCommand& c, V& v) {
  v.node(c.node, {.name = "node", .label = "node", .help = "node id (default: all)", .lo = -1, .positional = true,
                  .metavar = "N", .noun = "node id"});
}

template <class V>
void describe(PlaybackCommand& c, V& v) {
  v.oneOf(c, fields::kPlaybackActions);
}

}  // namespace mhg
