#include "mhg/control/command_table.h"

#include <cmath>

namespace mhg {
namespace {

using K = PlaybackCommand::Kind;

template <class C>
bool is(const Command& c) {
  return std::holds_alternative<C>(c);
}
bool playback(const Command& c, K kind) { return is<PlaybackCommand>(c) && std::get<PlaybackCommand>(c).kind == kind; }

std::string range(double lo, double hi) { return "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]"; }

// Checks every field against its Field; stops at the first problem.
struct Validator {
  const SceneLimits* scene;
  std::string error;
  int setFields = 0;
  std::vector<std::string> optionalNames;

  bool failed() const { return !error.empty(); }
  void fail(std::string e) {
    if (!failed()) error = std::move(e);
  }
  double scaled(const Field& f, double v) const { return f.extents && scene ? v * scene->extent : v; }

  void checkNumber(const Field& f, double v) {
    if (!std::isfinite(v)) return fail(std::string(f.label) + " must be finite");
    if (f.extents && !scene) return;
    const double lo = scaled(f, f.lo), hi = scaled(f, f.hi);
    if (v < lo || v > hi) fail(std::string(f.label) + " " + std::to_string(v) + " is outside " + range(lo, hi));
  }
  void optional(const Field& f, bool set) {
    setFields += set;
    optionalNames.push_back(f.wireName());
  }

  void node(int& v, const Field& f) {
    if (v == -1 && f.lo == -1) return;
    if (!scene) {
      if (v < 0) fail("unknown node " + std::to_string(v));
      return;
    }
    if (v < 0 || v >= scene->nodes)
      fail("unknown node " + std::to_string(v) + " (the scene has nodes 0.." + std::to_string(scene->nodes - 1) + ")");
  }
  void layer(int& v, const Field&) {
    if (v < 0 || (scene && v >= scene->layers))
      fail("unknown layer " + std::to_string(v) +
           (scene ? " (the scene has layers 0.." + std::to_string(scene->layers - 1) + ")" : std::string()));
  }
  void client(std::string& v, const Field& f) {
    if (v.size() < f.lo || v.size() > f.hi)
      fail(std::string(f.label) + " must have " + std::to_string(static_cast<int>(f.lo)) + ".." +
           std::to_string(static_cast<int>(f.hi)) + " characters");
  }
  template <size_t N>
  void choice(FreezeMode& v, const Field& f, const char* const (&)[N]) {
    if (static_cast<size_t>(v) >= N) fail(std::string(f.label) + " is not one of its choices");
  }
  void number(std::optional<double>& v, const Field& f) {
    optional(f, v.has_value());
    if (v) checkNumber(f, *v);
  }
  void vector(std::optional<Vec3>& v, const Field& f) {
    optional(f, v.has_value());
    if (!v) return;
    if (!v->allFinite()) return fail(std::string(f.label) + " must be finite");
    if (f.extents && !scene) return;
    const double max = scaled(f, f.hi);
    if (v->norm() > max)
      fail(std::string(f.label) + " has length " + std::to_string(v->norm()) + " above " + std::to_string(max));
  }
  void flag(bool& v, const Field& f) { optional(f, v); }
  template <size_t N>
  void oneOf(PlaybackCommand& c, const fields::Action (&actions)[N]) {
    for (const fields::Action& a : actions)
      if (a.kind == c.kind) {
        if (a.number)
          checkNumber(a.field, c.value);
        else if (!std::isfinite(c.value))
          fail(std::string(a.field.label) + " must be finite");
        return;
      }
    fail("unknown playback command");
  }
  void needsOne(const char* command) {
    if (setFields > 0 || failed()) return;
    fail(std::string(command) + " needs " + alternatives(optionalNames));
  }
};

}  // namespace

std::string alternatives(const std::vector<std::string>& words) {
  std::string list;
  for (size_t i = 0; i < words.size(); ++i) list += (i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + words[i];
  return list;
}

const std::vector<Verb>& verbs() {
  static const std::vector<Verb> table = {
      {"select", "select a layer and a node (per client)", SelectCommand{}, {}, is<SelectCommand>},
      {"freeze",
       "freeze a node's local motion",
       FreezeCommand{0, FreezeMode::Rest},
       {"rest", "hold"},
       [](const Command& c) { return is<FreezeCommand>(c) && std::get<FreezeCommand>(c).mode != FreezeMode::None; }},
      {"unfreeze",
       "let a node's network drive it again",
       FreezeCommand{0, FreezeMode::None},
       {},
       [](const Command& c) { return is<FreezeCommand>(c) && std::get<FreezeCommand>(c).mode == FreezeMode::None; }},
      {"offset", "offset a node's local motion (absolute values)", OffsetCommand{}, {}, is<OffsetCommand>},
      {"scale", "scale a node's motion magnitude", ScaleCommand{}, {}, is<ScaleCommand>},
      {"timewarp",
       "change a node's time: tau = speed (t - delay), or hold",
       TimeWarpCommand{},
       {},
       is<TimeWarpCommand>},
      {"reset", "reset one node's controls, or every node's", ResetCommand{}, {}, is<ResetCommand>},
      {"play", "play", PlaybackCommand{K::Play, 0.0}, {}, [](const Command& c) { return playback(c, K::Play); }},
      {"pause", "pause", PlaybackCommand{K::Pause, 0.0}, {}, [](const Command& c) { return playback(c, K::Pause); }},
      {"seek",
       "jump to a scene time",
       PlaybackCommand{K::Seek, 0.0},
       {},
       [](const Command& c) { return playback(c, K::Seek); }},
      {"speed",
       "playback speed",
       PlaybackCommand{K::Speed, 1.0},
       {},
       [](const Command& c) { return playback(c, K::Speed); }},
      {"loop",
       "loop playback",
       PlaybackCommand{K::Loop, 1.0},
       {},
       [](const Command& c) { return playback(c, K::Loop) && std::get<PlaybackCommand>(c).value != 0.0; }},
      {"once",
       "play once and stop at the end",
       PlaybackCommand{K::Loop, 0.0},
       {},
       [](const Command& c) { return playback(c, K::Loop) && std::get<PlaybackCommand>(c).value == 0.0; }},
  };
  return table;
}

const Verb* findVerb(const std::string& name) {
  for (const Verb& v : verbs())
    if (name == v.name) return &v;
  return nullptr;
}

const Verb& verbFor(const Command& command) {
  for (const Verb& v : verbs())
    if (v.writes(command)) return v;
  return verbs().front();  // unreachable: every command has a verb (tested)
}

std::string validate(const Command& command, const SceneLimits* scene) {
  Command copy = command;
  Validator v{scene, {}};
  std::visit([&](auto& c) { describe(c, v); }, copy);
  return v.error;
}

}  // namespace mhg
