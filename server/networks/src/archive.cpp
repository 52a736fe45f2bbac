#include "mhg/networks/archive.h"

#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "mhg/networks/network_stack.h"
#include "mhg/networks/state_dict.h"
#include "mhg/scene/format_error.h"

namespace mhg::networks {
namespace fs = std::filesystem;

namespace {

using Tensors = std::map<std::string, torch::Tensor>;

std::string layerKey(size_t l, const char* what) { return "layer" + std::to_string(l) + "." + what; }

// torch.save's format, or the module archive (torch::serialize) of bundles written before,
// both read by our checked state_dict reader: no TorchScript is compiled, every length and
// every view is checked against the file.
Tensors readTorchSave(const std::string& path) {
  Tensors tensors;
  for (auto& [name, t] : readStateDict(path))
    if (!tensors.emplace(name, t).second) throw FormatError(path, "holds '" + name + "' twice");
  return tensors;
}

}  // namespace

NetworkBank readNetworks(const std::string& path, const NetworkConfig& config, const InputNormalization& norm,
                         int nodes) {
  if (!fs::is_regular_file(path)) throw FormatError(path, "missing (the bundle's node networks)");
  try {
    const Tensors tensors = readTorchSave(path);
    std::vector<torch::Tensor> weights, biases;
    int in = config.inputDim();
    for (int l = 0; l <= config.hiddenLayers; ++l) {
      const int out = l == config.hiddenLayers ? NetworkConfig::kOutputDim : config.width;
      const auto wi = tensors.find(layerKey(l, "weight")), bi = tensors.find(layerKey(l, "bias"));
      if (wi == tensors.end() || bi == tensors.end())
        throw FormatError(path, "has no tensors for layer " + std::to_string(l));
      const torch::Tensor &w = wi->second, &b = bi->second;
      if (w.dtype() != torch::kFloat32 || b.dtype() != torch::kFloat32)
        throw FormatError(path, "layer " + std::to_string(l) + " is not float32");
      if (w.sizes() != torch::IntArrayRef({nodes, out, in}) ||
          b.sizes() != torch::IntArrayRef({nodes, out})) {
        std::ostringstream m;
        m << "layer " << l << " has shape " << w.sizes() << " / " << b.sizes() << ", expected ["
          << nodes << ", " << out << ", " << in << "] / [" << nodes << ", " << out
          << "] for the bundle's hierarchy and network size";
        throw FormatError(path, m.str());
      }
      weights.push_back(w);
      biases.push_back(b);
      in = out;
    }
    NetworkBank bank(config, norm, unstack(weights, biases));
    if (std::string e = bank.validate(); !e.empty()) throw FormatError(path, e);
    return bank;
  } catch (const FormatError&) {
    throw;
  } catch (const std::exception& e) {
    // LibTorch's zip reader and tensor code throw c10::Error; anything else from them is
    // still a file that is not what it should be.
    std::string what = e.what();
    if (const auto* c10 = dynamic_cast<const c10::Error*>(&e)) what = c10->what_without_backtrace();
    throw FormatError(path, "not a readable LibTorch archive (" + what.substr(0, what.find('\n')) + ")");
  }
}

void writeNetworks(const std::string& path, const NetworkBank& bank) {
  c10::Dict<std::string, torch::Tensor> tensors;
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
    tensors.insert(layerKey(l, "weight"), w);
    tensors.insert(layerKey(l, "bias"), b);
  }
  std::vector<char> bytes;
  try {
    bytes = torch::pickle_save(tensors);
  } catch (const c10::Error& e) {
    throw FormatError(path, "cannot write networks: " + std::string(e.what_without_backtrace()));
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out.flush()) throw FormatError(path, "cannot write " + tmp);
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw FormatError(path, "cannot move the written file into place: " + ec.message());
}

}  // namespace mhg::networks
