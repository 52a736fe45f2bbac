#pragma once
// Commands as text, in the words of the command table: "offset 2 --rot 0,0,0.5",
// "timewarp 1 --speed 0.5", "seek 0.25". mhg-ctl's subcommands, desktop command scripts and
// logs all read and write this one grammar.
#include <stdexcept>
#include <string>
#include <vector>

#include "mhg/control/command_table.h"

namespace mhg {

// Parses and validates (without a scene: node ids, layers and scene-relative lengths are the
// server's to check). Throws std::invalid_argument naming what is wrong. `client` names
// selections.
Command parseCommand(const std::vector<std::string>& words, const std::string& client);

// The words that parse back to `command` (numbers written to round-trip exactly).
std::vector<std::string> commandWords(const Command& command);
std::string commandText(const Command& command);

// Splits a line into words at blanks.
std::vector<std::string> splitWords(const std::string& line);

// A verb's words as the text grammar and its help see them.
struct VerbWord {
  std::string name;     // "--speed", or a positional's name ("node")
  std::string metavar;  // "S"; empty for a flag that takes no value
  std::string help;
  bool positional = false;
  bool required = false;
  std::string noun;                  // what a positional word is ("node id")
  std::vector<std::string> choices;  // for a choice
};
std::vector<VerbWord> verbWords(const Verb& verb);
// "freeze N [--mode MODE]"
std::string usage(const Verb& verb);

}  // namespace mhg
