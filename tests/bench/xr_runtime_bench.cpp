// The headless runtime's own cost per frame, through the real loader: how late xrWaitFrame
// wakes after its display tick, what a swapchain round (acquire, wait, release) costs, and
// xrEndFrame with a stereo projection layer, without and with eye capture. No rendering: the
// application does nothing between the calls.
//   mhg_xr_runtime_bench [--rate 90] [--size 1440x1584] [--frames 450] [--capture-frames 20]
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "../xr/xr_app.h"

using namespace mhg::test;

namespace {

double ms(std::chrono::steady_clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

struct Stats {
  std::vector<double> v;
  double q(double p) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[std::min(v.size() - 1, size_t(p * v.size()))];
  }
};

void row(const char* what, Stats s) {
  std::printf("| %s | %.3f | %.3f | %.3f |\n", what, s.q(0.5), s.q(0.99), s.q(1.0));
}

struct Run {
  Stats overshoot, swapchainRound, endFrame, capturedEndFrame;
};

// `every`: the runtime captures every Nth projection frame (0: none).
Run frames(XrApp& app, XrSwapchain swapchains[2], XrSpace space, int count, uint32_t w, uint32_t h, int64_t period,
           int every) {
  Run r;
  int shown = 0;
  for (int f = 0; f < count; ++f) {
    XrFrameState fs{XR_TYPE_FRAME_STATE};
    xrCheck(xrWaitFrame(app.session, nullptr, &fs), "xrWaitFrame");
    r.overshoot.v.push_back(double(app.now() - (fs.predictedDisplayTime - period)) * 1e-6);
    xrCheck(xrBeginFrame(app.session, nullptr), "xrBeginFrame");
    XrFrameEndInfo end{XR_TYPE_FRAME_END_INFO};
    end.displayTime = fs.predictedDisplayTime;
    end.environmentBlendMode = XR_ENVIRONMENT_BLEND_MODE_OPAQUE;
    XrCompositionLayerProjectionView pv[2] = {{XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW},
                                              {XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW}};
    XrCompositionLayerProjection layer{XR_TYPE_COMPOSITION_LAYER_PROJECTION};
    const XrCompositionLayerBaseHeader* layers[] = {reinterpret_cast<XrCompositionLayerBaseHeader*>(&layer)};
    if (fs.shouldRender) {
      for (int e = 0; e < 2; ++e) {
        const auto t0 = std::chrono::steady_clock::now();
        uint32_t index = 0;
        xrCheck(xrAcquireSwapchainImage(swapchains[e], nullptr, &index), "acquire");
        XrSwapchainImageWaitInfo wi{XR_TYPE_SWAPCHAIN_IMAGE_WAIT_INFO};
        wi.timeout = XR_INFINITE_DURATION;
        xrCheck(xrWaitSwapchainImage(swapchains[e], &wi), "wait");
        xrCheck(xrReleaseSwapchainImage(swapchains[e], nullptr), "release");
        r.swapchainRound.v.push_back(ms(std::chrono::steady_clock::now() - t0));
        pv[e].pose.orientation.w = 1;
        pv[e].subImage.swapchain = swapchains[e];
        pv[e].subImage.imageRect.extent = {int32_t(w), int32_t(h)};
      }
      layer.space = space;
      layer.viewCount = 2;
      layer.views = pv;
      end.layerCount = 1;
      end.layers = layers;
    }
    const auto t0 = std::chrono::steady_clock::now();
    xrCheck(xrEndFrame(app.session, &end), "xrEndFrame");
    if (!fs.shouldRender) continue;
    const bool captured = every > 0 && shown++ % every == 0;
    (captured ? r.capturedEndFrame : r.endFrame).v.push_back(ms(std::chrono::steady_clock::now() - t0));
  }
  return r;
}

Run session(double rate, uint32_t w, uint32_t h, int count, const std::string& captureDir, int every) {
  std::map<std::string, std::string> env = {{"MHG_XR_RATE_HZ", std::to_string(rate)},
                                            {"MHG_XR_VIEW_SIZE", std::to_string(w) + "x" + std::to_string(h)}};
  if (every > 0) {
    env["MHG_XR_CAPTURE_DIR"] = captureDir;
    env["MHG_XR_CAPTURE_EVERY"] = std::to_string(every);
  }
  XrApp app(withEnv(env));
  xrCheck(app.sessionResult, "xrCreateSession");
  xrCheck(app.begin(), "xrBeginSession");
  XrSwapchain swapchains[2];
  for (auto& sc : swapchains) sc = makeSwapchain(app.session, VK_FORMAT_R8G8B8A8_SRGB, w, h);
  const XrSpace local = app.referenceSpace(XR_REFERENCE_SPACE_TYPE_LOCAL);
  const Run r = frames(app, swapchains, local, count, w, h, int64_t(1e9 / rate + 0.5), every);
  for (auto sc : swapchains) xrDestroySwapchain(sc);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli("The headless OpenXR runtime's own cost per frame");
  double rate = 90;
  std::string size = "1440x1584";
  int count = 450, captureCount = 20;
  cli.add_option("--rate", rate, "display rate in Hz")->capture_default_str();
  cli.add_option("--size", size, "eye size WxH")->capture_default_str();
  cli.add_option("--frames", count, "frames without capture")->capture_default_str();
  cli.add_option("--capture-frames", captureCount, "frames with capture")->capture_default_str();
  CLI11_PARSE(cli, argc, argv);
  const auto x = size.find('x');
  const uint32_t w = std::stoul(size.substr(0, x)), h = std::stoul(size.substr(x + 1));
  const auto dir = std::filesystem::temp_directory_path() / ("mhg-xr-bench-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  Run plain = session(rate, w, h, count, "", 0);
  Run sparse = session(rate, w, h, count, dir.string(), 90);  // one frame a second
  Run every = session(rate, w, h, captureCount, dir.string(), 1);
  std::filesystem::remove_all(dir);
  std::printf("%.0f Hz, two %ux%u eyes (R8G8B8A8_SRGB), %d frames (%d with capture)\n\n", rate, w, h, count, captureCount);
  std::printf("| per frame | p50 ms | p99 ms | max ms |\n|---|---|---|---|\n");
  row("xrWaitFrame wakes after its tick", plain.overshoot);
  row("acquire + wait + release, one eye", plain.swapchainRound);
  row("xrEndFrame, stereo projection layer", plain.endFrame);
  row("xrEndFrame capturing both eyes, one frame a second", sparse.capturedEndFrame);
  row("xrEndFrame between those", sparse.endFrame);
  row("xrEndFrame capturing both eyes, every frame", every.capturedEndFrame);
  return 0;
}
