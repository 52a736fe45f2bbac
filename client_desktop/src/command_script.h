#pragma once
// Command scripts for the desktop client: one command per line, in mhg-ctl's words, after the
// index of the frame before which it is sent. '#' starts a comment.
//
//   # frame  command
//   5        freeze 1 --mode rest
//   12       offset 2 --rot 0,0,0.6
//   20       timewarp 3 --speed 0.5
#include <string>
#include <vector>

#include "mhg/control/commands.h"

namespace mhg::desktop {

struct ScriptEntry {
  int frame = 0;
  int line = 0;
  std::string text;
  Command command;
};

// Throws std::invalid_argument "PATH:LINE: what is wrong" for the first bad line.
std::vector<ScriptEntry> readScript(const std::string& path, const std::string& client);

}  // namespace mhg::desktop
