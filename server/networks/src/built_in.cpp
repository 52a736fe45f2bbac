#include "mhg/networks/built_in.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "mhg/scene/format_error.h"
#include "mhg/synth/scenes.h"

namespace mhg::networks {
namespace fs = std::filesystem;

namespace {

// Bumped whenever fitting changes, so stale caches are never served.
constexpr int kFitVersion = 2;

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

Model builtInModel(const BuiltInOptions& o, const Logger& log, FitReport* report) {
  const std::string key = cacheKey(o);
  const fs::path cached = o.cacheDir.empty() ? fs::path() : fs::path(o.cacheDir) / key;
  if (!o.cacheDir.empty() && fs::exists(cached / kBundleJson)) {
    try {
      Model m = readModel(cached.string());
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

  Model m;
  m.bundle = synth::toBundle(scene);
  ModelBundle& b = m.bundle;
  b.networkConfig = o.network;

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
       << ",\"position_error_rel_mean\":" << r.meanPositionError << ",\"position_error_rel_max\":" << r.maxPositionError
       << "}}";
  b.provenance = prov.str();

  if (!o.cacheDir.empty()) {
    // Written beside the entry and renamed into place, so readers never see half a bundle.
    const fs::path tmp = cached.string() + ".partial-" + std::to_string(::getpid());
    try {
      writeModel(tmp.string(), m);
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

}  // namespace mhg::networks
