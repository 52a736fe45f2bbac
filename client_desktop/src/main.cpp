// mhg-desktop: the desktop client. Connects to mhg-server, renders the motion hierarchical
// Gaussians with the shared Vulkan renderer, and controls their motion; with --headless it
// renders the streamed frames to PNG files instead of a window.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "command_script.h"
#include "headless.h"
#include "mhg/math/parse.h"
#include "mhg/net/security_flags.h"
#include "mhg/net/session.h"
#include "mhg/render/context.h"
#include "mhg/render/host_allocator.h"
#include "window_app.h"

int main(int argc, char** argv) {
  mhg::render::retainLargeAllocations();
  CLI::App app{"mhg-desktop: view and control a motion hierarchical Gaussian served by mhg-server"};
  mhg::net::SessionOptions session;
  session.client = "mhg-desktop-" + std::to_string(getpid());
  mhg::desktop::ViewOptions view;
  mhg::desktop::HeadlessOptions headless;
  mhg::desktop::WindowOptions window;
  bool isHeadless = false, noVsync = false;
  int width = 0, height = 0;
  std::string script, background, raster = "auto", logLevel = "info";
  app.add_option("--server", session.address, "server address HOST:PORT")->capture_default_str();
  app.add_option("--client", session.client, "client name for selections (default: mhg-desktop-PID)");
  app.add_option("--rate", session.rateHz, "motion frames per second to ask for")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  app.add_flag("--compact-frames", session.compactFrames, mhg::net::kCompactFramesHelp);
  app.add_flag("--delta-frames", session.deltaFrames, mhg::net::kDeltaFramesHelp);
  app.add_flag("--headless", isHeadless, "no window: render streamed frames to PNG files in --out");
  app.add_option("--frames", headless.frames, "headless: frames to render")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--out", headless.out, "headless: folder for frame_NNNN.png")->capture_default_str();
  app.add_option("--width", width, "image or window width (default 1280)")->check(CLI::Range(16, 8192));
  app.add_option("--height", height, "image or window height (default 720 headless, 800 window)")
      ->check(CLI::Range(16, 8192));
  app.add_option("--script", script, "command script: lines 'FRAME COMMAND...' in mhg-ctl's words")
      ->check(CLI::ExistingFile);
  app.add_option("--wait", headless.wait, "headless: seconds to wait for the server")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  app.add_option("--azimuth", view.azimuth, "camera azimuth, degrees")->capture_default_str();
  app.add_option("--elevation", view.elevation, "camera elevation, degrees")
      ->check(CLI::Range(-89.0, 89.0))
      ->capture_default_str();
  app.add_option("--distance", view.distance, "camera distance (0: frame the scene)")->check(CLI::NonNegativeNumber);
  app.add_option("--fov", view.fov, "horizontal field of view, degrees")
      ->check(CLI::Range(5.0, 150.0))
      ->capture_default_str();
  app.add_flag("--colour-by-node,--color-by-node", view.colorByNode, "paint Gaussians in their node's colour");
  app.add_option("--background", background, "background colour r,g,b in [0, 1]");
  app.add_option("--raster", raster, mhg::render::kRasterPathHelp)
      ->check(mhg::render::rasterPathProblem)
      ->capture_default_str();
  app.add_option("--screenshot", window.screenshot, "window: save a screenshot at the last frame (with --quit-after)");
  app.add_option("--quit-after", window.quitAfter, "window: close after this many frames")
      ->check(CLI::Range(1, 100000000));
  app.add_flag("--no-vsync", noVsync, "window: present without waiting for the display");
  app.add_option("--log", logLevel, "log level: debug, info, warn, error")
      ->check(CLI::IsMember({"debug", "info", "warn", "error"}))
      ->capture_default_str();
  mhg::net::SecurityFlags security;
  mhg::net::addSecurityFlags(app, &security);
  CLI11_PARSE(app, argc, argv);
  try {
    session.security = mhg::net::loadClientSecurity(security);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "mhg-desktop: %s\n", e.what());
    return 2;
  }
  // Logs go to stderr: stdout is for what a script may read (frames written, commands sent).
  spdlog::set_default_logger(spdlog::stderr_color_mt("mhg-desktop"));
  spdlog::set_level(spdlog::level::from_str(logLevel));
  if (!background.empty() && !mhg::parseColor(background, &view.background)) {
    std::fprintf(stderr, "mhg-desktop: --background: '%s' is not r,g,b with each in [0, 1]\n", background.c_str());
    return 2;
  }
  view.raster = *mhg::render::parseRasterPath(raster);
  std::vector<mhg::desktop::ScriptEntry> entries;
  if (!script.empty()) {
    try {
      entries = mhg::desktop::readScript(script, session.client);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "mhg-desktop: %s\n", e.what());
      return 2;
    }
  }
  try {
    mhg::net::ClientSession client(session);
    if (isHeadless) {
      headless.width = width ? width : 1280;
      headless.height = height ? height : 720;
      headless.script = std::move(entries);
      return mhg::desktop::runHeadless(client, view, headless);
    }
    window.width = width ? width : 1280;
    window.height = height ? height : 800;
    window.vsync = !noVsync;
    window.script = std::move(entries);
    return mhg::desktop::runWindow(client, view, window);
  } catch (const mhg::render::VulkanError& e) {
    std::fprintf(stderr, "mhg-desktop: Vulkan: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mhg-desktop: %s\n", e.what());
    return 1;
  }
}
