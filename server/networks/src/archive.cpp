#include "mhg/networks/archive.h"

#include <torch/torch.h>

#include <filesystem>
#include <sstream>

#include "mhg/networks/network_stack.h"
#include "mhg/scene/format_error.h"

namespace mhg::networks {
namespace fs = std::filesystem;

namespace {

std::string layerKey(size_t l, const char* what) { return "layer" + std::to_string(l) + "." + what; }

}  // namespace

NetworkBank readNetworks(const std::string& path, const NetworkConfig& config, const InputNormalization& norm,
                         int nodes) {
  if (!fs::is_regular_file(path)) throw FormatError(path, "missing (the bundle's node networks)");
  std::vector<torch::Tensor> weights, biases;
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    int in = config.inputDim();
    for (int l = 0; l <= config.hiddenLayers; ++l) {
      const int out = l == config.hiddenLayers ? NetworkConfig::kOutputDim : config.width;
      torch::Tensor w, b;
      if (!archive.try_read(layerKey(l, "weight"), w) || !archive.try_read(layerKey(l, "bias"), b))
        throw FormatError(path, "has no tensors for layer " + std::to_string(l));
      if (w.dtype() != torch::kFloat32 || b.dtype() != torch::kFloat32)
        throw FormatError(path, "layer " + std::to_string(l) + " is not float32");
      if (w.sizes() != torch::IntArrayRef({nodes, out, in}) || b.sizes() != torch::IntArrayRef({nodes, out})) {
        std::ostringstream m;
        m << "layer " << l << " has shape " << w.sizes() << " / " << b.sizes() << ", expected [" << nodes << ", " << out
          << ", " << in << "] / [" << nodes << ", " << out << "] for the bundle's hierarchy and network size";
        throw FormatError(path, m.str());
      }
      weights.push_back(w);
      biases.push_back(b);
      in = out;
    }
  } catch (const c10::Error& e) {
    const std::string what = e.what_without_backtrace();
    throw FormatError(path, "not a readable LibTorch archive (" + what.substr(0, what.find('\n')) + ")");
  }
  std::vector<NodeNetwork> nets = unstack(weights, biases);
  NetworkBank bank(config, norm, std::move(nets));
  if (std::string e = bank.validate(); !e.empty()) throw FormatError(path, e);
  return bank;
}

void writeNetworks(const std::string& path, const NetworkBank& bank) {
  torch::serialize::OutputArchive archive;
  const int nodes = bank.size();
  for (int l = 0; l <= bank.config().hiddenLayers; ++l) {
    const DenseLayer& first = bank.networks()[0].layers[l];
    torch::Tensor w = torch::empty({nodes, first.out, first.in});
    torch::Tensor b = torch::empty({nodes, first.out});
    for (int n = 0; n < nodes; ++n) {
      const DenseLayer& layer = bank.networks()[n].layers[l];
      std::copy(layer.weight.begin(), layer.weight.end(), w[n].data_ptr<float>());
      std::copy(layer.bias.begin(), layer.bias.end(), b[n].data_ptr<float>());
    }
    archive.write(layerKey(l, "weight"), w);
    archive.write(layerKey(l, "bias"), b);
  }
  const std::string tmp = path + ".tmp";
  try {
    archive.save_to(tmp);
  } catch (const c10::Error& e) {
    throw FormatError(path, "cannot write networks: " + std::string(e.what_without_backtrace()));
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw FormatError(path, "cannot move the written file into place: " + ec.message());
}

}  // namespace mhg::networks
