#pragma once
// Commands written in mhg-ctl's words, e.g. "offset 2 --rot 0,0,0.5" or "timewarp 1 --speed
// 0.5", for command scripts. Range checks stay with the controller; this checks the syntax.
#include <stdexcept>
#include <string>
#include <vector>

#include "mhg/hierarchy/commands.h"

namespace mhg {

// Throws std::invalid_argument naming the word that is wrong. `client` names selections.
Command parseCommand(const std::vector<std::string>& words, const std::string& client);

// Splits a line into words at blanks.
std::vector<std::string> splitWords(const std::string& line);

}  // namespace mhg
