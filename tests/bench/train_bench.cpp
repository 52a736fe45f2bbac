// One training iteration of static Gaussians (forward, L1 + 0.2 D-SSIM, backward, Adam), the
// workload of the OpenSplat CPU baseline in ../shared/reference/FACTS.md: D-NeRF Lego train
// views, Gaussians initialised at random in [-1.3, 1.3]^3, SH degree 0. Prints a Markdown table.
#include <CLI/CLI.hpp>
#include <torch/torch.h>

#include <chrono>
#include <cstdio>

#include "../support/conv_ssim.h"
#include "mhg/dataset/dnerf.h"
#include "mhg/train/losses.h"
#include "mhg/train/memory.h"
#include "mhg/train/rasterize.h"

using namespace mhg;
using Clock = std::chrono::steady_clock;

namespace {

struct Result {
  double ms = 0;
  int64_t visible = 0;
};

// convSsim: the loss's SSIM in LibTorch's conv2d form (the baseline of the fused one).
Result iterations(const dataset::Split& split, int res, int64_t n, int threads, int count, bool convSsim = false) {
  torch::set_num_threads(threads);
  std::vector<torch::Tensor> targets;
  std::vector<Camera> cams;
  for (const dataset::View& v : split.views) {
    torch::Tensor img = torch::tensor(v.image.color).reshape({v.image.height, v.image.width, 3});
    if (res != v.image.width)  // only 100x100 is at hand; timing does not depend on the content
      img = torch::nn::functional::interpolate(
                img.permute({2, 0, 1}).unsqueeze(0),
                torch::nn::functional::InterpolateFuncOptions().size(std::vector<int64_t>{res, res}).mode(torch::kBilinear).align_corners(false))
                .squeeze(0)
                .permute({1, 2, 0})
                .contiguous();
    targets.push_back(img);
    cams.push_back(Camera::fromBlender(v.camera.toBlender(), split.cameraAngleX, res, res));
  }
  torch::manual_seed(1);
  const double spacing = 2.6 / std::cbrt(static_cast<double>(n));  // mean spacing of the random points
  std::vector<torch::Tensor> p{(torch::rand({n, 3}) - 0.5) * 2.6, torch::full({n, 3}, std::log(0.5 * spacing)),
                               torch::cat({torch::ones({n, 1}), torch::zeros({n, 3})}, 1),
                               torch::full({n, 1}, std::log(0.1 / 0.9)), torch::rand({n, 1, 3}) - 0.5};
  for (torch::Tensor& t : p) t.set_requires_grad(true);
  torch::optim::Adam adam(p, torch::optim::AdamOptions(1e-3));
  std::vector<double> ms;
  Result r;
  for (int it = -2; it < count; ++it) {
    const auto t0 = Clock::now();
    const size_t k = static_cast<size_t>(it + 2) % cams.size();
    train::GaussianTensors g{p[0], p[1].exp(), p[2], torch::sigmoid(p[3]), p[4]};
    train::RenderAux aux;
    const torch::Tensor image = train::rasterize(g, cams[k], {Vec3f::Zero(), splat::kLowPass, threads}, &aux);
    const torch::Tensor loss = convSsim ? 0.8 * (image - targets[k]).abs().mean() + 0.2 * (1 - test::convSsim(image, targets[k]))
                                        : train::photometricLoss(image, targets[k]);
    adam.zero_grad();
    loss.backward();
    adam.step();
    if (it >= 0) ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    r.visible = aux.visible.sum().item<int64_t>();
  }
  std::sort(ms.begin(), ms.end());
  r.ms = ms[ms.size() / 2];
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mhg_train_bench: static training iterations, the OpenSplat CPU baseline's workload"};
  std::string data = MHG_DATA_DIR "/dnerf_lego_100";
  std::vector<int> resolutions{100, 200, 400};
  std::vector<int64_t> counts{10000, 20000, 50000, 200000};
  int iterationsPerCase = 10;
  app.add_option("--data", data, "D-NeRF dataset (its train split)")->capture_default_str();
  app.add_option("--resolutions", resolutions)->capture_default_str();
  app.add_option("--gaussians", counts)->capture_default_str();
  app.add_option("--iterations", iterationsPerCase, "timed iterations per case")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  train::retainFreedMemory();  // as mhg-train does
  const dataset::Split split = dataset::readSplit(data, "train");
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  // OpenSplat 1.1.5 CPU, same workload and kind of machine (FACTS.md): seconds per iteration at 20K.
  const std::map<int, double> openSplat{{100, 0.12}, {200, 0.48}, {400, 1.67}};
  std::printf("| resolution | Gaussians | ms / iteration (%d threads) | iterations / s | OpenSplat at 20K | speed-up |\n", cores);
  std::printf("|---|---|---|---|---|---|\n");
  for (int res : resolutions)
    for (int64_t n : counts) {
      const Result r = iterations(split, res, n, cores, iterationsPerCase);
      const bool base = n == 20000 && openSplat.count(res);
      std::printf("| %dx%d | %lldK | %.1f | %.1f | %s | %s |\n", res, res, static_cast<long long>(n / 1000), r.ms,
                  1000.0 / r.ms, base ? (std::to_string(openSplat.at(res) * 1000).substr(0, 5) + " ms").c_str() : "",
                  base ? (std::to_string(openSplat.at(res) * 1000 / r.ms).substr(0, 4) + "x").c_str() : "");
      std::fflush(stdout);
    }
  const Result one = iterations(split, 100, 20000, 1, iterationsPerCase);
  const Result all = iterations(split, 100, 20000, cores, iterationsPerCase);
  std::printf("\n100x100, 20K: 1 thread %.1f ms, %d threads %.1f ms (%.2fx)\n", one.ms, cores, all.ms, one.ms / all.ms);
  for (int res : resolutions) {
    const Result conv = iterations(split, res, 20000, cores, iterationsPerCase, true);
    const Result fused = iterations(split, res, 20000, cores, iterationsPerCase);
    std::printf("%dx%d, 20K, %d threads: SSIM as LibTorch conv2d %.1f ms, fused %.1f ms per iteration (%.2fx)\n", res, res,
                cores, conv.ms, fused.ms, conv.ms / fused.ms);
  }
  return 0;
}
