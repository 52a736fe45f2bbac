// Server motion step: every node's network, controls and composition for one frame, on one
// core, for 8/64/256 nodes at 30K and 340K Gaussians; beside it the per-Gaussian network
// evaluation that per-node serving replaces, and the bytes a frame costs on the wire.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <utility>

#include "mhg/hierarchy/motion_engine.h"
#include "mhg/hierarchy/node_network.h"
#include "mhg/synth/scenes.h"
#include "mhg/wire/convert.h"

using namespace mhg;

namespace {

struct Fixture {
  std::shared_ptr<const MotionTree> tree;
  std::shared_ptr<NetworkBank> bank;
  size_t gaussians = 0;
  Vec3 boundsMin, boundsMax;
  double duration = 4.0;  // seconds for scene time 0..1
  std::vector<Vec3f> positions;
  std::vector<int32_t> nodeIds;
};

// The branching scene at the asked size, with networks of the served shape.
const Fixture& fixture(int nodes, size_t gaussians) {
  static std::map<std::pair<int, size_t>, Fixture> cache;
  auto key = std::make_pair(nodes, gaussians);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  synth::SynthOptions o;
  o.nodes = nodes;
  o.gaussians = gaussians;
  o.shDegree = 0;
  const synth::SynthScene s = synth::makeScene("branching", o);
  Fixture f;
  f.tree = std::make_shared<const MotionTree>(s.tree);
  InputNormalization norm{0.5 * (s.boundsMin + s.boundsMax), 0.5 * s.extent()};
  f.bank = std::make_shared<NetworkBank>(NetworkBank::random(NetworkConfig{}, norm, nodes, 7));
  f.gaussians = s.cloud.size();
  f.boundsMin = s.boundsMin;
  f.boundsMax = s.boundsMax;
  f.duration = s.duration;
  for (size_t i = 0; i < s.cloud.size(); ++i) f.positions.push_back(s.cloud.position(i));
  f.nodeIds = s.cloud.nodeIds;
  return cache.emplace(key, std::move(f)).first->second;
}

// The step as it was before the serving kernels, for the comparison in one run: a sin and a
// cos per band and Eigen's matrix-vector products over the networks' own layout.
class EigenBank : public LocalMotionModel {
 public:
  explicit EigenBank(std::shared_ptr<const NetworkBank> bank) : bank_(std::move(bank)) {}
  MotionPrediction predict(int node, const Vec3& x, double tau) const override {
    const NetworkConfig& config = bank_->config();
    const InputNormalization& norm = bank_->normalization();
    float in[256], out[NetworkConfig::kOutputDim];
    const Vec3 u = (x - norm.center) / norm.scale;
    int k = 0;
    for (int a = 0; a < 3; ++a) in[k++] = static_cast<float>(u[a]);
    for (int b = 0; b < config.positionBands; ++b) {
      const double f = std::ldexp(1.0, b);
      for (int a = 0; a < 3; ++a) in[k++] = static_cast<float>(std::sin(f * u[a]));
      for (int a = 0; a < 3; ++a) in[k++] = static_cast<float>(std::cos(f * u[a]));
    }
    in[k++] = static_cast<float>(tau);
    for (int b = 0; b < config.timeBands; ++b) {
      const double f = std::ldexp(1.0, b);
      in[k++] = static_cast<float>(std::sin(f * tau));
      in[k++] = static_cast<float>(std::cos(f * tau));
    }
    bank_->forwardReference(node, in, out);
    return decodeOutput(norm, out);
  }

 private:
  std::shared_ptr<const NetworkBank> bank_;
};

// range(2) "half": 1 the serving kernels on float16 weights; range(3) "eigen": 1 the Eigen step
// before the serving kernels; neither: the serving kernels on float32 weights.
void BM_MotionStep(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)), static_cast<size_t>(state.range(1)));
  std::shared_ptr<const LocalMotionModel> model = f.bank;
  if (state.range(2)) model = std::make_shared<NetworkBank>(f.bank->withPrecision(WeightPrecision::Float16));
  if (state.range(3)) model = std::make_shared<EigenBank>(f.bank);
  const MotionEngine engine(f.tree, model);
  ControlState controls;
  controls.nodes.resize(f.tree->size());
  MotionFrame frame;
  double t = 0.0;
  for (auto _ : state) {
    engine.evaluate(t, controls, &frame);
    benchmark::DoNotOptimize(frame.nodes.data());
    t += 1.0 / 90.0 / 4.0;
    if (t > 1.0) t -= 1.0;
  }
  state.counters["nodes"] = f.tree->size();
  state.counters["gaussians"] = static_cast<double>(f.gaussians);
  v1::MotionFrame msg;
  msg.set_seq(1u << 30);
  msg.set_server_time_us(int64_t(1) << 50);
  wire::encodeFrame(frame, {}, {}, &msg);
  state.counters["wire_B_per_node"] = static_cast<double>(msg.ByteSizeLong()) / f.tree->size();
  state.counters["wire_B_per_frame"] = static_cast<double>(msg.ByteSizeLong());
  wire::encodeFrame(frame, wire::frameFormat(v1::FRAME_ENCODING_COMPACT, false), wire::anchorsOf(*f.tree), &msg);
  state.counters["compact_B_per_node"] = static_cast<double>(msg.ByteSizeLong()) / f.tree->size();
  // Delta frames: a second of 90 Hz frames, each against the two before, as pushed.
  const std::vector<Vec3> anchors = wire::anchorsOf(*f.tree);
  const wire::delta::Grid grid = wire::delta::gridFor(f.boundsMin, f.boundsMax);
  wire::delta::Codes last, beforeLast;
  size_t deltaBytes = 0;
  for (int k = 0; k <= 91; ++k) {
    engine.evaluate(0.3 + k / 90.0 / f.duration, controls, &frame);
    wire::delta::Codes now = wire::delta::quantise(frame, anchors, grid);
    const wire::delta::Codes against = wire::delta::predict(last, k > 1 ? &beforeLast : nullptr);
    wire::encodeDeltaFrame(frame, false, grid, now, k ? &against : nullptr, &msg);
    msg.set_frame_id((1u << 30) + k);
    msg.set_base_frame_id((1u << 30) + k - 1);
    msg.set_prior_frame_id((1u << 30) + k - 2);
    if (k > 1) deltaBytes += msg.ByteSizeLong();
    beforeLast = std::move(last);
    last = std::move(now);
  }
  state.counters["delta_B_per_node"] = static_cast<double>(deltaBytes) / 90.0 / f.tree->size();
}
BENCHMARK(BM_MotionStep)
    ->Apply([](benchmark::internal::Benchmark* b) {
      for (int64_t nodes : {8, 64, 256, 1024})
        for (int64_t gaussians : {30000, 340000})
          for (const auto& [half, eigen] : {std::pair<int64_t, int64_t>{0, 0}, {1, 0}, {0, 1}})
            b->Args({nodes, gaussians, half, eigen});
    })
    ->ArgNames({"nodes", "gaussians", "half", "eigen"})
    ->Unit(benchmark::kMicrosecond);

// With edits everywhere: freeze, scale, offset and a time-warp on every other node, so the
// as-learned parent chain is evaluated at several node times.
void BM_MotionStepEdited(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)), 30000);
  const MotionEngine engine(f.tree, f.bank);
  ControlState controls;
  controls.nodes.resize(f.tree->size());
  for (int n = 0; n < f.tree->size(); n += 2) {
    NodeControls& c = controls.nodes[n];
    c.scaleRot = 0.5;
    c.offsetRot = Vec3(0.1, 0, 0);
    c.warp.speed = 0.5;
    c.warp.delay = 0.1;
  }
  MotionFrame frame;
  for (auto _ : state) {
    engine.evaluate(0.4, controls, &frame);
    benchmark::DoNotOptimize(frame.nodes.data());
  }
}
BENCHMARK(BM_MotionStepEdited)->Arg(8)->Arg(64)->Arg(256)->ArgName("nodes")->Unit(benchmark::kMicrosecond);

// The baseline per-node serving replaces: each Gaussian's own network evaluation (the
// paper's LocMPred runs per Gaussian), on the same weights, same core.
void BM_PerGaussianNetworks(benchmark::State& state) {
  const Fixture& f = fixture(64, static_cast<size_t>(state.range(0)));
  const NetworkConfig& config = f.bank->config();
  std::vector<float> encoded(config.inputDim());
  float out[NetworkConfig::kOutputDim];
  for (auto _ : state) {
    for (size_t i = 0; i < f.gaussians; ++i) {
      encodeInput(config, f.bank->normalization(), f.positions[i].cast<double>(), 0.4, encoded.data());
      f.bank->forward(f.nodeIds[i], encoded.data(), out);
      benchmark::DoNotOptimize(out);
    }
  }
  state.counters["gaussians"] = static_cast<double>(f.gaussians);
}
BENCHMARK(BM_PerGaussianNetworks)->Arg(30000)->ArgName("gaussians")->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
