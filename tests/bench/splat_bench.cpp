// The CPU reference rasterizer at 1280x720 on the built-in robot arm, all cores.
#include <benchmark/benchmark.h>

#include <map>

#include "mhg/splat/rasterizer.h"
#include "mhg/synth/scenes.h"

using namespace mhg;

namespace {

const synth::SynthScene& scene(size_t gaussians) {
  static std::map<size_t, synth::SynthScene> cache;
  auto it = cache.find(gaussians);
  if (it == cache.end()) it = cache.emplace(gaussians, synth::makeScene("robot_arm", {1, gaussians, 3})).first;
  return it->second;
}

void BM_ReferenceRasterizer(benchmark::State& state) {
  const synth::SynthScene& s = scene(static_cast<size_t>(state.range(0)));
  const Camera cam = Camera::lookAt(Vec3(1.6, -1.9, 1.3), Vec3(0, 0, 0.55), Vec3::UnitZ(), 0.9, 1280, 720);
  std::vector<Rigid> transforms(s.tree.size());
  splat::RenderOptions o;
  o.threads = static_cast<int>(state.range(1));
  for (auto _ : state) benchmark::DoNotOptimize(splat::render(s.cloud, cam, o, &transforms).color.data());
  state.counters["gaussians"] = static_cast<double>(s.cloud.size());
}
BENCHMARK(BM_ReferenceRasterizer)
    ->ArgsProduct({{30000, 100000, 340000}, {1, 2}})
    ->ArgNames({"gaussians", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
