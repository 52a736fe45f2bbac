#pragma once
// Includes LibTorch: for the trainer, the fitting and tests only, never for widely used headers.
// The node networks as one LibTorch module: every node's MLP stacked along a leading node
// dimension, so a training step is one batched matrix product per layer for all nodes.
#include <torch/torch.h>

#include "mhg/hierarchy/node_network.h"

namespace mhg::networks {

class NetworkStackImpl : public torch::nn::Module {
 public:
  NetworkStackImpl(const NetworkConfig& config, int nodes);
  // x: [nodes, batch, inputDim] -> [nodes, batch, kOutputDim]
  torch::Tensor forward(const torch::Tensor& x);
  // One node's network on its own batch: x [batch, inputDim] -> [batch, kOutputDim].
  torch::Tensor forwardNode(int node, const torch::Tensor& x);
  const NetworkConfig& config() const { return config_; }

  NetworkBank toBank(const InputNormalization& norm) const;
  void load(const NetworkBank& bank);

 private:
  NetworkConfig config_;
  int nodes_;
  std::vector<torch::Tensor> weights_;  // [nodes, in, out]
  std::vector<torch::Tensor> biases_;   // [nodes, 1, out]
};
TORCH_MODULE(NetworkStack);

// Per-node networks from per-layer tensors stacked over nodes: weights [nodes, out, in]
// (the DenseLayer layout), biases [nodes, out].
std::vector<NodeNetwork> unstack(const std::vector<torch::Tensor>& weights, const std::vector<torch::Tensor>& biases);

}  // namespace mhg::networks
