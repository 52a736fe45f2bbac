#include "mhg/networks/network_stack.h"

#include <cmath>

namespace mhg::networks {

NetworkStackImpl::NetworkStackImpl(const NetworkConfig& config, int nodes) : config_(config), nodes_(nodes) {
  int in = config.inputDim();
  for (int l = 0; l <= config.hiddenLayers; ++l) {
    const bool head = l == config.hiddenLayers;
    const int out = head ? NetworkConfig::kOutputDim : config.width;
    // He initialisation; a small head so untrained networks predict motion near identity.
    const double stddev = (head ? 0.1 : 1.0) * std::sqrt(2.0 / in);
    weights_.push_back(register_parameter("w" + std::to_string(l), torch::randn({nodes, in, out}) * stddev));
    biases_.push_back(register_parameter("b" + std::to_string(l), torch::zeros({nodes, 1, out})));
    in = out;
  }
}

torch::Tensor NetworkStackImpl::forward(const torch::Tensor& x) {
  torch::Tensor h = x;
  for (size_t l = 0; l < weights_.size(); ++l) {
    h = torch::baddbmm(biases_[l], h, weights_[l]);
    if (l + 1 < weights_.size()) h = torch::relu(h);
  }
  return h;
}

torch::Tensor NetworkStackImpl::forwardNode(int node, const torch::Tensor& x) {
  torch::Tensor h = x;
  for (size_t l = 0; l < weights_.size(); ++l) {
    h = torch::addmm(biases_[l][node], h, weights_[l][node]);
    if (l + 1 < weights_.size()) h = torch::relu(h);
  }
  return h;
}

std::vector<NodeNetwork> unstack(const std::vector<torch::Tensor>& weights, const std::vector<torch::Tensor>& biases) {
  const int nodes = weights.empty() ? 0 : static_cast<int>(weights[0].size(0));
  std::vector<NodeNetwork> nets(nodes);
  for (size_t l = 0; l < weights.size(); ++l) {
    const torch::Tensor w = weights[l].detach().contiguous();
    const torch::Tensor b = biases[l].detach().reshape({nodes, -1}).contiguous();
    const int out = static_cast<int>(w.size(1)), in = static_cast<int>(w.size(2));
    for (int n = 0; n < nodes; ++n) {
      DenseLayer layer;
      layer.in = in;
      layer.out = out;
      const float* wp = w[n].data_ptr<float>();
      const float* bp = b[n].data_ptr<float>();
      layer.weight.assign(wp, wp + static_cast<size_t>(in) * out);
      layer.bias.assign(bp, bp + out);
      nets[n].layers.push_back(std::move(layer));
    }
  }
  return nets;
}

NetworkBank NetworkStackImpl::toBank(const InputNormalization& norm) const {
  // The module keeps W as [in, out] for baddbmm; DenseLayer wants out x in.
  std::vector<torch::Tensor> w;
  for (const torch::Tensor& t : weights_) w.push_back(t.transpose(1, 2));
  return NetworkBank(config_, norm, unstack(w, biases_));
}

void NetworkStackImpl::load(const NetworkBank& bank) {
  torch::NoGradGuard guard;
  for (size_t l = 0; l < weights_.size(); ++l)
    for (int n = 0; n < nodes_; ++n) {
      const DenseLayer& layer = bank.networks()[n].layers[l];
      auto w = torch::from_blob(const_cast<float*>(layer.weight.data()), {layer.out, layer.in});
      weights_[l][n].copy_(w.transpose(0, 1));
      biases_[l][n][0].copy_(torch::from_blob(const_cast<float*>(layer.bias.data()), {layer.out}));
    }
}

}  // namespace mhg::networks
