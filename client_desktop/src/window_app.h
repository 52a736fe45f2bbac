#pragma once
// The interactive client: a GLFW window with the splat view, an orbit/pan/zoom camera and
// the ImGui panel.
#include <string>
#include <vector>

#include "command_script.h"
#include "mhg/net/session.h"
#include "view_options.h"

namespace mhg::desktop {

struct WindowOptions {
  int width = 1280, height = 800;
  bool vsync = true;
  std::string screenshot;  // save the window here at frame `quitAfter` (or the last frame)
  int quitAfter = 0;       // close after this many frames (0: when the user closes it)
  std::vector<ScriptEntry> script;
};

// Returns the process exit code; problems go to stderr.
int runWindow(net::ClientSession& session, const ViewOptions& view, const WindowOptions& options);

}  // namespace mhg::desktop
