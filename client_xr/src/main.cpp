// mhg-xr: the VR client. Runs on any OpenXR 1.0 runtime with Vulkan (a headset's, or the
// project's headless one), draws the scene mhg-server streams in stereo, and edits its
// motion with the controllers.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>

#include "mhg/math/parse.h"
#include "mhg/net/security_flags.h"
#include "mhg/net/session.h"
#include "mhg/render/context.h"
#include "mhg/render/host_allocator.h"
#include "openxr.h"
#include "xr_client.h"

namespace {

std::atomic<bool> stopRequested{false};
void onSignal(int) { stopRequested.store(true); }

}  // namespace

int main(int argc, char** argv) {
  mhg::render::retainLargeAllocations();
  CLI::App app{"mhg-xr: view and control a motion hierarchical Gaussian served by mhg-server, in a headset"};
  mhg::xr::ClientOptions options;
  options.client = "mhg-xr-" + std::to_string(getpid());
  std::string background, raster = "auto", logLevel = "info";
  double pullMs = options.pullTimeout * 1e3;
  app.add_option("--server", options.server, "server address HOST:PORT")->capture_default_str();
  app.add_option("--client", options.client, "client name for selections (default: mhg-xr-PID)");
  app.add_option("--pull-timeout", pullMs,
                 "milliseconds to wait for the frame at the display time before drawing the newest")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  app.add_option("--scene-size", options.sceneSize, "metres the scene's largest side spans at first")
      ->check(CLI::Range(0.01, 100.0))
      ->capture_default_str();
  app.add_flag("--colour-by-node,--color-by-node", options.colorByNode, "paint Gaussians in their node's colour");
  bool noOverlay = false;
  app.add_flag("--no-overlay", noOverlay,
               "draw the splats only: no rays, no readout, no tint where a ray points (clean captures)");
  app.add_option("--background", background, "background colour r,g,b in [0, 1]");
  app.add_flag("--compact-frames", options.compactFrames, mhg::net::kCompactFramesHelp);
  app.add_option("--raster", raster, mhg::render::kRasterPathHelp)
      ->check(mhg::render::rasterPathProblem)
      ->capture_default_str();
  app.add_option("--frames", options.frames,
                 "end the session after this many rendered frames (0: when the runtime ends it)")
      ->check(CLI::Range(0, 100000000))
      ->capture_default_str();
  app.add_option("--frame-log", options.frameLog, "write one JSON line per frame (times, stages) to this file");
  app.add_flag("--validation", options.validation, "enable the Vulkan validation layers");
  app.add_option("--log", logLevel, "log level: debug, info, warn, error")
      ->check(CLI::IsMember({"debug", "info", "warn", "error"}))
      ->capture_default_str();
  mhg::net::SecurityFlags security;
  mhg::net::addSecurityFlags(app, &security);
  app.footer(
      "Runs on the OpenXR runtime the loader finds (XR_RUNTIME_JSON, or the active runtime). Without a headset, "
      "the project's headless runtime: XR_RUNTIME_JSON=" MHG_XR_HEADLESS_MANIFEST);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    options.security = mhg::net::loadClientSecurity(security);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "mhg-xr: %s\n", e.what());
    return 2;
  }
  options.pullTimeout = pullMs * 1e-3;
  options.raster = *mhg::render::parseRasterPath(raster);
  options.overlay = !noOverlay;
  spdlog::set_default_logger(spdlog::stderr_color_mt("mhg-xr"));
  spdlog::set_level(spdlog::level::from_str(logLevel));
  if (!background.empty() && !mhg::parseColor(background, &options.background)) {
    std::fprintf(stderr, "mhg-xr: --background: '%s' is not r,g,b with each in [0, 1]\n", background.c_str());
    return 2;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  try {
    return mhg::xr::runClient(options, stopRequested);
  } catch (const mhg::xr::XrFailure& e) {
    if (e.result() == XR_ERROR_RUNTIME_UNAVAILABLE) {
      const char* json = std::getenv("XR_RUNTIME_JSON");
      std::fprintf(stderr,
                   "mhg-xr: no OpenXR runtime (XR_ERROR_RUNTIME_UNAVAILABLE; XR_RUNTIME_JSON=%s): connect a headset's "
                   "runtime, or run on the headless one: XR_RUNTIME_JSON=%s\n",
                   json ? json : "(unset)", MHG_XR_HEADLESS_MANIFEST);
      return 2;
    }
    std::fprintf(stderr, "mhg-xr: OpenXR: %s\n", e.what());
    return 2;
  } catch (const mhg::render::VulkanError& e) {
    std::fprintf(stderr, "mhg-xr: Vulkan: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mhg-xr: %s\n", e.what());
    return 1;
  }
}
