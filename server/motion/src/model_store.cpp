#include "mhg/server/model_store.h"

#include <torch/torch.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "fit.h"
#include "mhg/scene/format_error.h"
#include "mhg/synth/scenes.h"
#include "mhg/server/network_stack.h"

namespace mhg::server {
namespace fs = std::filesystem;

namespace {

// Bumped whenever fitting changes, so stale caches are never served.
constexpr int kFitVersion = 2;

std::string layerKey(size_t l, const char* what) { return "layer" + std::to_string(l) + "." + what; }

uint64_t fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string cacheKey(const BuiltInOptions& o) {
  std::ostringstream k;
  k << o.scene << "-s" << o.seed << "-g" << o.gaussians << "-sh" << o.shDegree;
  if (o.scene == "branching") k << "-n" << o.nodes;
  std::ostringstream full;
  full << k.str() << "|" << o.network.positionBands << "," << o.network.timeBands << "," << o.network.width << ","
       << o.network.hiddenLayers << "|" << o.fitSteps << "|fit" << kFitVersion << "|scene" << synth::kSceneVersion;
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(fnv1a(full.str())));
  return k.str() + "-" + std::string(hash, 8);
}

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
        m << "layer " << l << " has shape " << w.sizes() << " / " << b.sizes() << ", expected [" << nodes << ", "
          << out << ", " << in << "] / [" << nodes << ", " << out << "] for the bundle's hierarchy and network size";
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

ServedModel loadModel(const std::string& dir) {
  ServedModel m;
  m.bundle = readBundle(dir);
  m.networks = std::make_shared<NetworkBank>(readNetworks((fs::path(dir) / kBundleNetworks).string(),
                                                          m.bundle.networkConfig, m.bundle.normalization,
                                                          m.bundle.tree.size()));
  return m;
}

void saveModel(const std::string& dir, const ServedModel& m) {
  writeBundle(dir, m.bundle);
  writeNetworks((fs::path(dir) / kBundleNetworks).string(), *m.networks);
}

ServedModel builtInModel(const BuiltInOptions& o, const Logger& log, FitReport* report) {
  const std::string key = cacheKey(o);
  const fs::path cached = o.cacheDir.empty() ? fs::path() : fs::path(o.cacheDir) / key;
  if (!o.cacheDir.empty() && fs::exists(cached / kBundleJson)) {
    try {
      ServedModel m = loadModel(cached.string());
      if (log) log("loaded fitted built-in scene from cache " + cached.string());
      return m;
    } catch (const FormatError& e) {
      if (log) log(std::string("cache entry unusable, refitting: ") + e.what());
    }
  }
  synth::SynthOptions so;
  so.seed = o.seed;
  so.gaussians = o.gaussians;
  so.shDegree = o.shDegree;
  so.nodes = o.nodes;
  const synth::SynthScene scene = synth::makeScene(o.scene, so);

  ServedModel m;
  m.bundle = synth::toBundle(scene);
  ModelBundle& b = m.bundle;
  b.networkConfig = o.network;
  b.ranges.translation = std::max(1e-6, maxTranslation(scene.tree, scene.motion));

  FitOptions fo;
  fo.network = o.network;
  fo.normalization = b.normalization;
  fo.steps = o.fitSteps;
  fo.seed = o.seed;
  fo.extent = scene.extent();
  if (log)
    log("fitting " + std::to_string(scene.tree.size()) + " node networks to the analytic motion of '" + scene.name +
        "'");
  FitReport local;
  FitReport& r = report ? *report : local;
  m.networks = std::make_shared<NetworkBank>(fitNetworks(scene.tree, scene.motion, fo, log, &r));
  char summary[256];
  std::snprintf(summary, sizeof summary,
                "fit done in %.1f s: rotation error mean %.3f deg, max %.3f deg; anchor position error mean %.4f%%, "
                "max %.4f%% of the scene size",
                r.seconds, r.meanRotationErrorDeg, r.maxRotationErrorDeg, 100 * r.meanPositionError,
                100 * r.maxPositionError);
  if (log) log(summary);
  std::ostringstream prov;
  prov << "{\"source\":\"built-in scene\",\"scene\":\"" << o.scene << "\",\"seed\":" << o.seed
       << ",\"fit\":{\"steps\":" << r.steps << ",\"seconds\":" << r.seconds
       << ",\"rotation_error_deg_mean\":" << r.meanRotationErrorDeg
       << ",\"rotation_error_deg_max\":" << r.maxRotationErrorDeg
       << ",\"position_error_rel_mean\":" << r.meanPositionError
       << ",\"position_error_rel_max\":" << r.maxPositionError << "}}";
  b.provenance = prov.str();

  if (!o.cacheDir.empty()) {
    // Written beside the entry and renamed into place, so readers never see half a bundle.
    const fs::path tmp = cached.string() + ".partial-" + std::to_string(::getpid());
    try {
      saveModel(tmp.string(), m);
      std::error_code ec;
      fs::remove_all(cached, ec);
      fs::rename(tmp, cached, ec);
      if (ec) throw FormatError(cached.string(), ec.message());
      if (log) log("cached fitted scene in " + cached.string());
    } catch (const std::exception& e) {
      std::error_code ec;
      fs::remove_all(tmp, ec);
      if (log) log(std::string("could not cache the fitted scene: ") + e.what());
    }
  }
  return m;
}

}  // namespace mhg::server
