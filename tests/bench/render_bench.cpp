// The Vulkan splat renderer per frame on each raster path, and each of its stages submitted
// alone (wall clock, so the split is honest on any device, lavapipe included), against the CPU
// reference rasterizer on the same frames. Robot arm, SH degree 3 (--sh-degree), new node transforms every
// frame (as streamed), fixed camera. Prints a Markdown table for docs/BENCHMARKS.md.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <thread>

#include "mhg/imaging/orbit.h"
#include "mhg/imaging/png.h"
#include "mhg/math/so3.h"
#include "mhg/render/context.h"
#include "mhg/render/host_allocator.h"
#include "mhg/render/splat_renderer.h"
#include "mhg/synth/scenes.h"

using namespace mhg;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

std::vector<Rigid> jitter(size_t nodes, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 0.01);
  std::vector<Rigid> out(nodes);
  for (Rigid& r : out) {
    r.q = so3::exp(Vec3(n(rng), n(rng), n(rng)));
    r.t = Vec3(n(rng), n(rng), n(rng));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  // As the clients do, so the graphics path is timed at its fastest whatever ran before it.
  render::retainLargeAllocations();
  CLI::App app{"mhg_render_bench: Vulkan splat renderer vs the CPU reference"};
  std::vector<size_t> sizes{30000, 100000, 340000};
  int width = 1280, height = 720, frames = 10, referenceFrames = 3, shDegree = 3;
  std::vector<std::string> paths{"graphics", "compute"};
  app.add_option("--sizes", sizes, "Gaussian counts")->capture_default_str();
  app.add_option("--raster", paths, "raster paths to time: graphics, compute")
      ->check(CLI::IsMember({"graphics", "compute"}))
      ->capture_default_str();
  app.add_option("--sh-degree", shDegree, "SH degree of the scene's colours")
      ->check(CLI::Range(0, 3))
      ->capture_default_str();
  app.add_option("--width", width)->capture_default_str();
  app.add_option("--height", height)->capture_default_str();
  app.add_option("--frames", frames, "timed frames per size")->check(CLI::Range(1, 10000))->capture_default_str();
  app.add_option("--reference-frames", referenceFrames, "timed reference frames (0: skip)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  render::VulkanContext context;
  std::vector<std::unique_ptr<render::SplatRenderer>> renderers;
  for (const std::string& p : paths)
    renderers.push_back(std::make_unique<render::SplatRenderer>(context, *render::parseRasterPath(p)));
  std::printf("device: %s, %dx%d\n\n", context.deviceName().c_str(), width, height);
  std::printf(
      "| Gaussians | raster path | frame + readback | transform | project | sort | raster | empty submit | reference "
      "(%d threads) | reference / Vulkan | first path / this | PSNR |\n",
      static_cast<int>(std::thread::hardware_concurrency()));
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  auto timed = [&](const std::function<void(VkCommandBuffer)>& record, int reps) {
    std::vector<double> ms;
    for (int f = -1; f < reps; ++f) {
      const auto t0 = Clock::now();
      context.submitAndWait(record);
      if (f >= 0) ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    return median(ms);
  };
  std::mt19937 rng(1);
  for (size_t n : sizes) {
    synth::SynthOptions o;
    o.gaussians = n;
    o.shDegree = shDegree;
    const synth::SynthScene s = synth::makeScene("robot_arm", o);
    const Camera cam =
        OrbitView::framing(s.boundsMin, s.boundsMax, 0.7, width, height, -1.0, 0.35).camera(width, height);
    std::vector<Vec3f> colors;
    for (const MotionNode& node : s.tree.nodes()) colors.emplace_back(node.color[0], node.color[1], node.color[2]);
    // The reference on one frame's transforms, timed once per size.
    const std::vector<Rigid> last = jitter(s.tree.size(), rng);
    render::ViewSettings settings;
    settings.background = Vec3f(1, 1, 1);
    std::vector<double> ref;
    Image reference;
    splat::RenderOptions ro;
    ro.background = settings.background;
    for (int f = 0; f < referenceFrames; ++f) {
      const auto t0 = Clock::now();
      reference = splat::render(s.cloud, cam, ro, &last);
      ref.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    const double r = median(ref);
    double first = 0;
    for (size_t p = 0; p < renderers.size(); ++p) {
      render::SplatRenderer& renderer = *renderers[p];
      renderer.setScene(s.cloud, colors);
      std::vector<double> wall;
      Image frame;                         // reused, as a client drawing frame after frame does
      for (int f = -2; f < frames; ++f) {  // two warm-up frames
        renderer.setNodeTransforms(jitter(s.tree.size(), rng));
        const auto t0 = Clock::now();
        renderer.render(cam, settings, frame);
        if (f >= 0) wall.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      }
      render::SplatTarget target(renderer, width, height);
      // The short transform pass gets more samples: its budget is tight (3 ms at 340K).
      const double transform = timed([&](VkCommandBuffer cmd) { renderer.recordTransform(cmd); }, 5 * frames);
      const double project = timed([&](VkCommandBuffer cmd) { renderer.recordProject(cmd, cam, settings); }, frames);
      const double sort = timed([&](VkCommandBuffer cmd) { renderer.recordSort(cmd); }, frames);
      const double raster = timed([&](VkCommandBuffer cmd) { renderer.recordRaster(cmd, target); }, frames);
      const double idle = timed([](VkCommandBuffer) {}, 5 * frames);  // an empty submission, for scale
      renderer.setNodeTransforms(last);
      const Image gpu = renderer.render(cam, settings);
      renderer.setScene(GaussianCloud{}, {});  // free the device memory for the next path
      const double w = median(wall);
      if (p == 0) first = w;
      char refText[64] = "-", ratio[32] = "-", quality[32] = "-";
      if (referenceFrames > 0) {
        std::snprintf(refText, sizeof refText, "%.1f ms", r);
        std::snprintf(ratio, sizeof ratio, "%.1fx", r / w);
        std::snprintf(quality, sizeof quality, "%.1f dB", psnr(gpu, reference));
      }
      std::printf("| %zuK | %s | %.1f ms | %.2f ms | %.2f ms | %.2f ms | %.1f ms | %.2f ms | %s | %s | %.1fx | %s |\n",
                  n / 1000, render::rasterPathName(renderer.rasterPath()), w, transform, project, sort, raster, idle,
                  refText, ratio, first / w, quality);
      std::fflush(stdout);
    }
  }
  return 0;
}
