// Baseline for the serving path: the same node networks evaluated by LibTorch, all nodes in
// one batched product per layer (one point per node), beside the Eigen path the server uses.
#include <benchmark/benchmark.h>

#include "mhg/networks/network_stack.h"

using namespace mhg;

namespace {

void BM_TorchBatchedPerNode(benchmark::State& state) {
  torch::NoGradGuard guard;
  at::set_num_threads(1);
  const int nodes = static_cast<int>(state.range(0));
  networks::NetworkStack net(NetworkConfig{}, nodes);
  const torch::Tensor x = torch::randn({nodes, 1, NetworkConfig{}.inputDim()});
  for (auto _ : state) benchmark::DoNotOptimize(net->forward(x).data_ptr<float>());
}
BENCHMARK(BM_TorchBatchedPerNode)->Arg(8)->Arg(64)->Arg(256)->ArgName("nodes")->Unit(benchmark::kMicrosecond);

void BM_EigenPerNode(benchmark::State& state) {
  const int nodes = static_cast<int>(state.range(0));
  networks::NetworkStack net(NetworkConfig{}, nodes);
  const NetworkBank bank = net->toBank(InputNormalization{});
  std::vector<float> in(NetworkConfig{}.inputDim(), 0.1f);
  float out[NetworkConfig::kOutputDim];
  for (auto _ : state)
    for (int n = 0; n < nodes; ++n) {
      bank.forward(n, in.data(), out);
      benchmark::DoNotOptimize(out);
    }
}
BENCHMARK(BM_EigenPerNode)->Arg(8)->Arg(64)->Arg(256)->ArgName("nodes")->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
