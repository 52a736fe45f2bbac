#pragma once
// Random motion trees with every edge type, and random node networks, for tests and benchmarks.
#include <memory>
#include <random>

#include "mhg/hierarchy/motion_tree.h"
#include "mhg/hierarchy/node_network.h"

namespace mhg::test {

inline MotionTree randomTree(int nodes, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<MotionNode> list(nodes);
  for (int i = 0; i < nodes; ++i) {
    MotionNode& m = list[i];
    m.id = i;
    m.name = "n" + std::to_string(i);
    m.canonicalCenter = Vec3(u(rng), u(rng), u(rng));
    m.anchor = Vec3(u(rng), u(rng), u(rng));
    if (i == 0) continue;
    m.parent = std::uniform_int_distribution<int>(std::max(0, i - 4), i - 1)(rng);
    m.layer = list[m.parent].layer + 1;
    const EdgeType types[3] = {EdgeType::Unconstrained, EdgeType::Rigid, EdgeType::NonRigid};
    m.edge = types[i % 3];
  }
  return MotionTree(std::move(list));
}

inline std::shared_ptr<NetworkBank> randomBank(int nodes, unsigned seed, NetworkConfig config = {}) {
  // Larger head weights than the default initialisation, so every node clearly moves.
  NetworkBank bank = NetworkBank::random(config, InputNormalization{}, nodes, seed);
  std::vector<NodeNetwork> nets = bank.networks();
  for (NodeNetwork& n : nets)
    for (float& w : n.layers.back().weight) w *= 8.0f;
  return std::make_shared<NetworkBank>(config, InputNormalization{}, std::move(nets));
}

}  // namespace mhg::test
