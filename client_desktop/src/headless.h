#pragma once
// Headless mode: no window; renders the streamed frames offscreen to PNG files, sending the
// command script's commands on the way. Used by tests and by the demo without a display.
#include <string>
#include <vector>

#include "command_script.h"
#include "mhg/net/session.h"
#include "view_options.h"

namespace mhg::desktop {

struct HeadlessOptions {
  int frames = 1;
  std::string out = "frames";
  int width = 1280, height = 720;
  double wait = 30.0;  // seconds to wait for the server (at start, or after it went away)
  std::vector<ScriptEntry> script;
};

// Returns the process exit code; problems go to stderr.
int runHeadless(net::ClientSession& session, const ViewOptions& view, const HeadlessOptions& options);

}  // namespace mhg::desktop
