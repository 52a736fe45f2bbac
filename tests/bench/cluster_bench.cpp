// HDBSCAN on motion-feature-sized input (8 dimensions, a few blobs with noise): the exact path
// at 5K, 10K and 20K points (the default cap; Prim's tree is O(n^2)) and the subsampled path
// at 60K (a fast-profile scene's Gaussian budget), one thread.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "mhg/cluster/hdbscan.h"

namespace {

std::vector<float> blobs(size_t n, size_t dims) {
  std::mt19937 rng(1);
  std::normal_distribution<float> g(0.f, 0.05f);
  std::uniform_int_distribution<int> which(0, 7);
  std::vector<float> p(n * dims);
  for (size_t i = 0; i < n; ++i) {
    const int b = which(rng);
    for (size_t d = 0; d < dims; ++d) p[i * dims + d] = static_cast<float>((b >> (d % 3)) & 1) + g(rng);
  }
  return p;
}

void BM_Hdbscan(benchmark::State& state) {
  const size_t n = static_cast<size_t>(state.range(0)), dims = 8;
  const std::vector<float> p = blobs(n, dims);
  mhg::cluster::HdbscanOptions o;
  o.minClusterSize = 30;
  int clusters = 0;
  for (auto _ : state) clusters = mhg::cluster::hdbscan(p.data(), n, dims, o).clusters;
  state.counters["clusters"] = clusters;
}
BENCHMARK(BM_Hdbscan)->Arg(5000)->Arg(10000)->Arg(20000)->Arg(60000)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
