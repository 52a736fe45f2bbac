// Baseline for the serving path: the same node networks evaluated by LibTorch, all nodes in
// one batched product per layer (one point per node), beside the Eigen path the server uses.
// And what a decomposition step's motion costs: the hierarchy's motion of every Gaussian,
// forward and backward, per Gaussian and per node, on a robot arm's tree.
#include <benchmark/benchmark.h>

#include "mhg/networks/hierarchy_motion.h"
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

// robot_arm's shape: a base, four links in a chain, two fingers on the last (6 layers).
MotionTree armTree() {
  std::vector<MotionNode> nodes(7);
  for (int i = 0; i < 7; ++i) {
    nodes[i].id = i;
    nodes[i].name = "n" + std::to_string(i);
    nodes[i].parent = i == 0 ? -1 : (i <= 4 ? i - 1 : 4);
    nodes[i].layer = i == 0 ? 0 : (i <= 4 ? i : 5);
    nodes[i].edge = i == 0 ? EdgeType::Root : (i <= 4 ? EdgeType::Rigid : EdgeType::NonRigid);
  }
  return MotionTree(std::move(nodes));
}

void hierarchyStep(benchmark::State& state, networks::MotionMode mode) {
  at::set_num_threads(2);
  const int64_t n = state.range(0);
  const MotionTree tree = armTree();
  networks::NetworkStack net(NetworkConfig{}, tree.size());
  const torch::Tensor nodeOf = torch::randint(tree.size(), {n}, torch::kInt64);
  const torch::Tensor x = torch::rand({n, 3});
  for (auto _ : state) {
    net->zero_grad();
    const networks::RigidBatch m = networks::hierarchyMotion(net, InputNormalization{}, tree, nodeOf, x, 0.3, mode);
    (m.apply(x).sum() + m.q.sum()).backward();
  }
  state.SetItemsProcessed(state.iterations() * n);
}
void BM_HierarchyMotionPerGaussian(benchmark::State& s) { hierarchyStep(s, networks::MotionMode::PerGaussian); }
void BM_HierarchyMotionPerNode(benchmark::State& s) { hierarchyStep(s, networks::MotionMode::PerNode); }
BENCHMARK(BM_HierarchyMotionPerGaussian)->Arg(10000)->Arg(30000)->ArgName("gaussians")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HierarchyMotionPerNode)->Arg(10000)->Arg(30000)->ArgName("gaussians")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
