#pragma once
// One line of every verb of the command table, valid on the built-in robot arm (6 nodes, 4
// layers). A verb added to the table without a line here fails the command-table tests.
#include <string>
#include <vector>

namespace mhg::test {

inline const std::vector<std::string>& commandSamples() {
  static const std::vector<std::string> lines = {
      "select --layer 2 --node 2",
      "freeze 2 --mode hold",
      "unfreeze 2",
      "freeze 3",
      "offset 4 --rot 0,0,0.3 --pivot 0.01,0,0 --trans 0,0.1,0",
      "scale 1 --rot 0.5 --trans 2",
      "timewarp 5 --speed 2 --delay 0.1",
      "timewarp 5 --hold 0.3",
      "timewarp 5 --release",
      "reset 4",
      "reset",
      "pause",
      "seek 0.4",
      "speed 0.5",
      "once",
      "loop",
      "play",
  };
  return lines;
}

}  // namespace mhg::test
