#pragma once
// The command vocabulary: the words people write (mhg-ctl's subcommands, desktop scripts, the
// VR client's log) and the one validation every command passes, wherever it comes from.
// The fields of each command are described once, in commands.h.
#include <string>
#include <vector>

#include "mhg/control/commands.h"

namespace mhg {

// A word of the text grammar. Several verbs may make the same command: "freeze" and
// "unfreeze" make a FreezeCommand, "play", "seek", "loop", "once"... a PlaybackCommand.
struct Verb {
  const char* name;
  const char* help;
  Command preset;  // the command before the verb's words are read
  // For a verb whose command has a choice field: the choices it takes in text (empty: the
  // verb fixes the choice itself, as "unfreeze" does).
  std::vector<std::string> choices;
  // True when `command` is what this verb writes (for printing a command as text).
  bool (*writes)(const Command& command);
};

const std::vector<Verb>& verbs();
// Null when no verb has that name.
const Verb* findVerb(const std::string& name);
// The verb that writes `command`.
const Verb& verbFor(const Command& command);

// "a", "a or b", "a, b or c": how messages list alternatives.
std::string alternatives(const std::vector<std::string>& words);

// What a scene allows; a command checked without one gets every check that needs no scene.
struct SceneLimits {
  int nodes = 0;
  int layers = 0;
  double extent = 1.0;  // scene size: lengths with Field::extents are bounded by multiples of it
};

// Empty when every field of `command` is in range (and finite), else the first problem. With
// `scene`, node ids, layers and lengths relative to the scene are checked too.
std::string validate(const Command& command, const SceneLimits* scene = nullptr);

}  // namespace mhg
