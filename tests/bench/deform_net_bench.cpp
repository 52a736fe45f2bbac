// The deformation network's training step (forward, then backward from a random gradient at
// its outputs) on N points: LibTorch's operators (DeformNetImpl::forwardReference) against the
// fused kernels, both instruction sets, in one run. Prints a Markdown table of medians.
#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "mhg/train/deform_model.h"
#include "mhg/train/memory.h"

using namespace mhg;
using Clock = std::chrono::steady_clock;

namespace {

struct Timing {
  double forward = 0, step = 0;  // ms: the forward alone, forward + backward
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

Timing measure(train::DeformNet& net, int64_t n, bool fused, int reps) {
  torch::manual_seed(1);
  const torch::Tensor x = (torch::rand({n, 3}) - 0.5) * 2.6;
  const torch::Tensor g1 = torch::randn({n, 3}), g2 = torch::randn({n, 4}), g3 = torch::randn({n, 3});
  std::vector<double> forward, step;
  for (int r = -2; r < reps; ++r) {
    for (auto& p : net->parameters()) p.mutable_grad() = torch::Tensor();
    const auto t0 = Clock::now();
    auto [dx, dq, ds] = fused ? net->forward(x, 0.4) : net->forwardReference(x, 0.4);
    const auto t1 = Clock::now();
    torch::autograd::backward({dx, dq, ds}, {g1, g2, g3});
    const auto t2 = Clock::now();
    if (r < 0) continue;  // warm-up
    forward.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    step.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
  }
  return {median(forward), median(step)};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Times the deformation network's training step: LibTorch against the fused kernels"};
  std::vector<int64_t> points{10000, 27000, 60000};
  int reps = 20, threads = 2, layers = 4, width = 64, positionBands = 6, timeBands = 6;
  app.add_option("--points", points, "point counts")->capture_default_str();
  app.add_option("--reps", reps, "timed repetitions (median)")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "LibTorch / OpenMP threads")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--layers", layers, "network layers (the fast profile's by default)")->capture_default_str();
  app.add_option("--width", width, "network width")->capture_default_str();
  app.add_option("--position-bands", positionBands)->capture_default_str();
  app.add_option("--time-bands", timeBands)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  torch::set_num_threads(threads);
  train::retainFreedMemory();
  train::DeformNet net(train::DeformNetConfig{layers, width, positionBands, timeBands});
  std::printf("network %dx%d, %d / %d bands, %d threads, median of %d\n\n", layers, width, positionBands, timeBands,
              threads, reps);
  std::printf(
      "| points | LibTorch forward / step | fused AVX2 forward / step | step speed-up | fused portable step | speed-up "
      "|\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (int64_t n : points) {
    unsetenv("MHG_SIMD");
    const Timing ref = measure(net, n, false, reps), wide = measure(net, n, true, reps);
    setenv("MHG_SIMD", "portable", 1);
    const Timing narrow = measure(net, n, true, reps);
    unsetenv("MHG_SIMD");
    std::printf("| %lldK | %.2f / %.2f ms | %.2f / %.2f ms | **%.2fx** | %.2f ms | %.2fx |\n",
                static_cast<long long>(n / 1000), ref.forward, ref.step, wide.forward, wide.step, ref.step / wide.step,
                narrow.step, ref.step / narrow.step);
    std::fflush(stdout);
  }
}
