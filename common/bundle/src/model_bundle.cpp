#include "mhg/bundle/model_bundle.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "mhg/scene/format_error.h"
#include "mhg/scene/ply.h"

namespace mhg {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Typed access to JSON fields with errors naming the field's path.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  const json& at(const json& j, const std::string& key, const std::string& where) const {
    if (!j.is_object()) fail(where + " is not an object");
    auto it = j.find(key);
    if (it == j.end()) fail("missing field " + where + "." + key);
    return *it;
  }
  double number(const json& j, const std::string& key, const std::string& where) const {
    const json& v = at(j, key, where);
    if (!v.is_number()) fail(where + "." + key + " must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(where + "." + key + " must be finite");
    return d;
  }
  long long integer(const json& j, const std::string& key, const std::string& where) const {
    const json& v = at(j, key, where);
    if (!v.is_number_integer()) fail(where + "." + key + " must be an integer");
    return v.get<long long>();
  }
  std::string string(const json& j, const std::string& key, const std::string& where) const {
    const json& v = at(j, key, where);
    if (!v.is_string()) fail(where + "." + key + " must be a string");
    return v.get<std::string>();
  }
  Vec3 vec3(const json& j, const std::string& key, const std::string& where) const {
    const json& v = at(j, key, where);
    if (!v.is_array() || v.size() != 3) fail(where + "." + key + " must be an array of 3 numbers");
    Vec3 out;
    for (int k = 0; k < 3; ++k) {
      if (!v[k].is_number()) fail(where + "." + key + " must be an array of 3 numbers");
      out[k] = v[k].get<double>();
    }
    if (!out.allFinite()) fail(where + "." + key + " must be finite");
    return out;
  }
  [[noreturn]] void fail(const std::string& problem) const { throw FormatError(file_, problem); }

 private:
  std::string file_;
};

json vec3Json(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

void writeText(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw FormatError(path.string(), "cannot open for writing");
    out << text;
    out.flush();
    if (!out) throw FormatError(path.string(), "write failed");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw FormatError(path.string(), "cannot move the written file into place: " + ec.message());
}

}  // namespace

std::string ModelBundle::validate() const {
  if (std::string e = tree.validate(); !e.empty()) return "hierarchy: " + e;
  if (std::string e = cloud.validate(); !e.empty()) return "gaussians: " + e;
  if (std::string e = networkConfig.validate(); !e.empty()) return "networks: " + e;
  if (!(duration > 0.0) || !std::isfinite(duration)) return "scene duration must be positive";
  if (!boundsMin.allFinite() || !boundsMax.allFinite() || (boundsMax - boundsMin).minCoeff() < 0.0)
    return "scene bounds must be finite with min <= max";
  if (!(normalization.scale > 0.0) || !normalization.center.allFinite()) return "network normalisation is invalid";
  std::vector<size_t> owned(tree.size(), 0);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const int id = cloud.nodeIds[i];
    if (!tree.contains(id))
      return "Gaussian " + std::to_string(i) + " belongs to node " + std::to_string(id) + ", which does not exist";
    ++owned[id];
  }
  for (int n = 0; n < tree.size(); ++n)
    if (owned[n] != tree.node(n).gaussians)
      return "node " + std::to_string(n) + " claims " + std::to_string(tree.node(n).gaussians) +
             " Gaussians but owns " + std::to_string(owned[n]);
  return {};
}

double largestDisplacement(const GaussianCloud& canonical, const std::vector<Vec3f>& moved) {
  double m = 0;
  for (size_t i = 0; i < std::min(canonical.size(), moved.size()); ++i)
    m = std::max(m, static_cast<double>((moved[i] - canonical.position(i)).cwiseAbs().maxCoeff()));
  return m;
}

ModelBundle readBundle(const std::string& dir) {
  const fs::path jsonPath = fs::path(dir) / kBundleJson;
  if (!fs::is_directory(dir)) throw FormatError(dir, "not a directory");
  std::ifstream in(jsonPath);
  if (!in) throw FormatError(jsonPath.string(), "cannot open file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw FormatError(jsonPath.string(), std::string("invalid JSON: ") + e.what());
  }
  const Reader r(jsonPath.string());
  if (r.string(j, "format", "bundle") != "mhg-bundle") r.fail("format is not 'mhg-bundle'");
  const long long version = r.integer(j, "version", "bundle");
  if (version != kBundleFormatVersion)
    r.fail("format version " + std::to_string(version) + " is not supported (this build reads version " +
           std::to_string(kBundleFormatVersion) + ")");

  ModelBundle b;
  const json& scene = r.at(j, "scene", "bundle");
  b.sceneName = r.string(scene, "name", "scene");
  b.duration = r.number(scene, "duration_s", "scene");
  const json& bounds = r.at(scene, "bounds", "scene");
  b.boundsMin = r.vec3(bounds, "min", "scene.bounds");
  b.boundsMax = r.vec3(bounds, "max", "scene.bounds");
  const json& ranges = r.at(j, "motion_ranges", "bundle");
  b.ranges.rotation = r.number(ranges, "rotation", "motion_ranges");
  b.ranges.position = r.number(ranges, "position", "motion_ranges");
  b.ranges.translation = r.number(ranges, "translation", "motion_ranges");

  const json& nets = r.at(j, "networks", "bundle");
  b.networkConfig.positionBands = static_cast<int>(r.integer(nets, "position_bands", "networks"));
  b.networkConfig.timeBands = static_cast<int>(r.integer(nets, "time_bands", "networks"));
  b.networkConfig.width = static_cast<int>(r.integer(nets, "width", "networks"));
  b.networkConfig.hiddenLayers = static_cast<int>(r.integer(nets, "hidden_layers", "networks"));
  if (r.integer(nets, "outputs", "networks") != NetworkConfig::kOutputDim)
    r.fail("networks.outputs must be " + std::to_string(NetworkConfig::kOutputDim));
  const json& norm = r.at(nets, "normalization", "networks");
  b.normalization.center = r.vec3(norm, "center", "networks.normalization");
  b.normalization.scale = r.number(norm, "scale", "networks.normalization");

  const json& nodes = r.at(j, "nodes", "bundle");
  if (!nodes.is_array()) r.fail("nodes must be an array");
  std::vector<MotionNode> list;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const json& n = nodes[i];
    const std::string where = "nodes[" + std::to_string(i) + "]";
    MotionNode m;
    m.id = static_cast<int>(r.integer(n, "id", where));
    m.parent = static_cast<int>(r.integer(n, "parent", where));
    m.layer = static_cast<int>(r.integer(n, "layer", where));
    const std::string edge = r.string(n, "edge", where);
    if (!parseEdgeType(edge, &m.edge)) r.fail(where + ".edge '" + edge + "' is not root, uc, rc or nc");
    m.name = r.string(n, "name", where);
    const Vec3 color = r.vec3(n, "color", where);
    m.color = {static_cast<float>(color.x()), static_cast<float>(color.y()), static_cast<float>(color.z())};
    m.canonicalCenter = r.vec3(n, "canonical_center", where);
    m.anchor = r.vec3(n, "anchor", where);
    const long long g = r.integer(n, "gaussians", where);
    if (g < 0) r.fail(where + ".gaussians must not be negative");
    m.gaussians = static_cast<size_t>(g);
    list.push_back(m);
  }
  b.tree = MotionTree(std::move(list));
  if (auto it = j.find("provenance"); it != j.end()) b.provenance = it->dump();

  const json& gauss = r.at(j, "gaussians", "bundle");
  const std::string plyName = r.string(gauss, "file", "gaussians");
  if (plyName.find('/') != std::string::npos || plyName.find("..") != std::string::npos)
    r.fail("gaussians.file must be a file name inside the bundle");
  b.cloud = readPly((fs::path(dir) / plyName).string());
  const long long count = r.integer(gauss, "count", "gaussians");
  if (count != static_cast<long long>(b.cloud.size()))
    r.fail("gaussians.count is " + std::to_string(count) + " but " + plyName + " holds " +
           std::to_string(b.cloud.size()));

  if (std::string e = b.validate(); !e.empty()) r.fail(e);
  return b;
}

void writeBundle(const std::string& dir, const ModelBundle& b) {
  if (std::string e = b.validate(); !e.empty()) throw FormatError(dir, "refusing to write an invalid bundle: " + e);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw FormatError(dir, "cannot create directory: " + ec.message());
  json j;
  j["format"] = "mhg-bundle";
  j["version"] = kBundleFormatVersion;
  j["scene"] = {{"name", b.sceneName},
                {"duration_s", b.duration},
                {"bounds", {{"min", vec3Json(b.boundsMin)}, {"max", vec3Json(b.boundsMax)}}}};
  j["motion_ranges"] = {{"rotation", b.ranges.rotation}, {"position", b.ranges.position},
                        {"translation", b.ranges.translation}};
  j["gaussians"] = {{"file", kBundleGaussians}, {"count", b.cloud.size()}, {"sh_degree", b.cloud.shDegree}};
  j["networks"] = {{"file", kBundleNetworks},
                   {"position_bands", b.networkConfig.positionBands},
                   {"time_bands", b.networkConfig.timeBands},
                   {"width", b.networkConfig.width},
                   {"hidden_layers", b.networkConfig.hiddenLayers},
                   {"outputs", NetworkConfig::kOutputDim},
                   {"normalization", {{"center", vec3Json(b.normalization.center)}, {"scale", b.normalization.scale}}}};
  json nodes = json::array();
  for (const MotionNode& m : b.tree.nodes())
    nodes.push_back({{"id", m.id},
                     {"parent", m.parent},
                     {"layer", m.layer},
                     {"edge", edgeTypeName(m.edge)},
                     {"name", m.name},
                     {"color", json::array({m.color[0], m.color[1], m.color[2]})},
                     {"canonical_center", vec3Json(m.canonicalCenter)},
                     {"anchor", vec3Json(m.anchor)},
                     {"gaussians", m.gaussians}});
  j["nodes"] = nodes;
  if (!b.provenance.empty()) j["provenance"] = json::parse(b.provenance, nullptr, false);
  writePly((fs::path(dir) / kBundleGaussians).string(), b.cloud);
  writeText(fs::path(dir) / kBundleJson, j.dump(2) + "\n");
}

}  // namespace mhg
