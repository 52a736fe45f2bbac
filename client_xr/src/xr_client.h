#pragma once
// mhg-xr's application: an OpenXR session on Vulkan that draws the served scene in stereo.
// Each frame it maps the predicted display time to scene time on the control state's
// playback clock, pulls that frame from the server, draws both eyes with the shared splat
// renderer, composites them with the overlay into the runtime's swapchains, and turns the
// controllers into edits (interaction.h). It follows every session state and leaves through
// STOPPING and EXITING when asked to stop.
#include <atomic>
#include <string>

#include "mhg/math/types.h"
#include "mhg/net/security.h"
#include "mhg/render/splat_renderer.h"

namespace mhg::xr {

struct ClientOptions {
  std::string server = "127.0.0.1:50051";
  net::ClientSecurity security;
  std::string client = "mhg-xr";  // the name selections are made under
  double pullTimeout = 0.003;     // seconds to wait for a pulled frame before drawing the newest
  double sceneSize = 0.6;         // metres the scene's largest side spans at first
  Vec3f background = Vec3f(0.05f, 0.05f, 0.06f);
  bool colorByNode = false;
  render::RasterPath raster = render::RasterPath::Auto;
  bool compactFrames = false;  // the compact frame encoding for pulled frames
  bool overlay = true;         // rays and readout over the splats
  bool validation = false;     // Vulkan validation layers
  std::string frameLog;        // one JSON line per frame, when set
  uint64_t frames = 0;         // stop (through the session's exit) after this many rendered frames; 0: no limit
};

// Runs until the session ends. `stop` (set by a signal handler) asks the runtime to end the
// session. Returns the exit code: 0 when the session ended normally, 1 when it was lost.
// Throws XrFailure, VulkanError or std::runtime_error for what stops it from starting.
int runClient(const ClientOptions& options, const std::atomic<bool>& stop);

}  // namespace mhg::xr
