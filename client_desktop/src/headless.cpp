#include "headless.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "mhg/render/context.h"
#include "mhg/render/splat_renderer.h"
#include "mhg/imaging/png.h"
#include "mhg/viewer/viewer.h"

namespace mhg::desktop {
namespace {

using Clock = std::chrono::steady_clock;

// Waits until `ready()` or `seconds` pass, telling the user what the session is doing.
template <typename Ready>
bool waitFor(net::ClientSession& session, double seconds, Ready ready) {
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  std::string said;
  while (Clock::now() < until) {
    if (ready()) return true;
    const net::SessionStatus s = session.status();
    if (s.link != net::Link::Live && s.message != said) {
      std::fprintf(stderr, "mhg-desktop: %s\n", s.message.c_str());
      said = s.message;
    }
    // Sleep until something can change the answer: a new frame when live, the link otherwise.
    uint64_t counter = 0;
    if (s.link == net::Link::Live && session.latestFrame(nullptr, &counter)) session.waitFrame(counter, 0.05);
    else session.waitLive(0.05);
  }
  return ready();
}

}  // namespace

int runHeadless(net::ClientSession& session, const ViewOptions& view, const HeadlessOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(options.out, ec);
  if (ec) {
    std::fprintf(stderr, "mhg-desktop: cannot create %s: %s\n", options.out.c_str(), ec.message().c_str());
    return 1;
  }
  render::VulkanContext context;
  render::SplatRenderer renderer(context, view.raster);
  spdlog::info("raster: {} ({})", render::rasterPathName(renderer.rasterPath()), context.deviceName());
  viewer::Viewer viewer(renderer, session);

  if (!waitFor(session, options.wait, [&] { return session.status().link == net::Link::Live && session.scene(); })) {
    std::fprintf(stderr, "mhg-desktop: gave up after %.0f s: %s\n", options.wait, session.status().message.c_str());
    return 1;
  }
  viewer.update();
  const auto scene = viewer.scene();
  const Camera camera = view.orbit(scene->boundsMin, scene->boundsMax, options.width, options.height)
                                   .camera(options.width, options.height);
  render::ViewSettings settings;
  settings.background = view.background;
  settings.colorByNode = view.colorByNode;

  size_t next = 0;
  uint64_t rendered = 0, wantVersion = 0;
  double renderSeconds = 0;
  render::FrameTimings gpu;
  for (int f = 0; f < options.frames; ++f) {
    for (; next < options.script.size() && options.script[next].frame <= f; ++next) {
      const ScriptEntry& e = options.script[next];
      const CommandResult r = session.send(e.command);
      if (!r.ok) {
        std::fprintf(stderr, "mhg-desktop: script line %d (%s): %s\n", e.line, e.text.c_str(), r.error.c_str());
        return 1;
      }
      std::printf("frame %d: %s -> version %llu\n", f, e.text.c_str(), static_cast<unsigned long long>(r.version));
      wantVersion = std::max(wantVersion, r.version);
    }
    // A new frame, computed after every command sent so far.
    const bool got = waitFor(session, options.wait, [&] {
      viewer.update();
      return viewer.hasFrame() && viewer.frameCounter() != rendered && viewer.frame().version >= wantVersion;
    });
    if (!got) {
      std::fprintf(stderr, "mhg-desktop: no frame from the server for %.0f s: %s\n", options.wait,
                   session.status().message.c_str());
      return 1;
    }
    if (viewer.scene() != scene) {
      std::fprintf(stderr, "mhg-desktop: the server now serves another scene; stopping\n");
      return 1;
    }
    rendered = viewer.frameCounter();
    const auto start = Clock::now();
    const Image image = renderer.render(camera, settings);
    renderSeconds += std::chrono::duration<double>(Clock::now() - start).count();
    const render::FrameTimings t = renderer.timings();
    gpu.transform += t.transform;
    gpu.project += t.project;
    gpu.sort += t.sort;
    gpu.raster += t.raster;
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04d.png", f);
    const std::string path = (std::filesystem::path(options.out) / name).string();
    try {
      writePng(path, image);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mhg-desktop: %s\n", e.what());
      return 1;
    }
    std::printf("%s time %.4f version %llu\n", path.c_str(), viewer.frame().time,
                static_cast<unsigned long long>(viewer.frame().version));
    std::fflush(stdout);
  }
  const double n = std::max(1, options.frames);
  spdlog::info("{} frames of {}x{} on {}: {:.1f} ms each (GPU: transform {:.2f}, project {:.2f}, sort {:.2f}, raster {:.2f} ms)",
               options.frames, options.width, options.height, context.deviceName(), 1e3 * renderSeconds / n,
               gpu.transform / n, gpu.project / n, gpu.sort / n, gpu.raster / n);
  return 0;
}

}  // namespace mhg::desktop
