#include "mhg/train/dgs_import.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "mhg/scene/format_error.h"
#include "mhg/scene/ply.h"
#include "staged_files.h"
#include "mhg/networks/state_dict.h"

namespace mhg::train {
namespace fs = std::filesystem;

namespace {

constexpr int kDgsPositionBands = 10;  // DGS's multires for positions, every dataset

// The iterations N with both DIR/point_cloud/iteration_N/point_cloud.ply and
// DIR/deform/iteration_N/deform.pth, in increasing order.
std::vector<int> iterations(const fs::path& dir) {
  std::vector<int> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "deform", ec)) {
    const std::string name = e.path().filename().string();
    int n = 0;
    char tail = 0;
    if (std::sscanf(name.c_str(), "iteration_%d%c", &n, &tail) != 1 || n < 0) continue;
    if (fs::is_regular_file(e.path() / "deform.pth") &&
        fs::is_regular_file(dir / "point_cloud" / name / "point_cloud.ply"))
      out.push_back(n);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string shape(const torch::Tensor& t) {
  std::string s;
  for (int64_t d : t.sizes()) s += (s.empty() ? "" : " x ") + std::to_string(d);
  return s.empty() ? "a scalar" : s;
}

// The layout of DGS's network from its state_dict's shapes; every name must be one DGS's
// DeformNetwork has.
DeformNetConfig layoutOf(const std::string& file, const std::map<std::string, torch::Tensor>& sd) {
  if (sd.count("branch_w.weight") || sd.count("branch_v.weight"))
    throw FormatError(file, "is a 6-DoF network (DGS's is_6dof: a screw motion head, branch_w and branch_v); only "
                            "its translation head (gaussian_warp) can be imported");
  auto get = [&](const std::string& key) -> const torch::Tensor& {
    const auto it = sd.find(key);
    if (it == sd.end()) throw FormatError(file, "has no '" + key + "' (is it DGS's deform.pth?)");
    if (it->second.dim() != 2 && it->second.dim() != 1)
      throw FormatError(file, "'" + key + "' is " + shape(it->second) + ", not a layer's");
    return it->second;
  };
  DeformNetConfig c;
  c.positionBands = kDgsPositionBands;
  c.encodingsFirstAtSkip = true;
  c.linearScaleOffset = true;
  c.layers = 0;
  while (sd.count("linear." + std::to_string(c.layers) + ".weight")) ++c.layers;
  if (c.layers < 2) throw FormatError(file, "has " + std::to_string(c.layers) + " layers 'linear.N', not at least 2");
  const torch::Tensor& first = get("linear.0.weight");
  if (first.dim() != 2) throw FormatError(file, "'linear.0.weight' is " + shape(first) + ", not a matrix");
  c.width = static_cast<int>(first.size(0));
  const int position = 3 * (1 + 2 * kDgsPositionBands);
  int timeInputs = static_cast<int>(first.size(1)) - position;
  if (sd.count("timenet.0.weight")) {  // the Blender layout
    const torch::Tensor &in = get("timenet.0.weight"), &out = get("timenet.2.weight");
    if (in.dim() != 2 || out.dim() != 2 || out.size(1) != in.size(0))
      throw FormatError(file, "its time network is " + shape(in) + " then " + shape(out) + ", which do not chain");
    c.timeNetWidth = static_cast<int>(in.size(0));
    c.timeNetOutputs = static_cast<int>(out.size(0));
    if (timeInputs != c.timeNetOutputs)
      throw FormatError(file, "'linear.0.weight' takes " + std::to_string(first.size(1)) + " inputs, not the " +
                                  std::to_string(position + c.timeNetOutputs) + " of the encodings and time network");
    timeInputs = static_cast<int>(in.size(1));
  }
  if (timeInputs < 1 || timeInputs % 2 == 0)
    throw FormatError(file, "the time encoding has " + std::to_string(timeInputs) + " inputs, not 1 + 2 x bands");
  c.timeBands = (timeInputs - 1) / 2;
  return c;
}

// Our module's parameter for each of DGS's names.
std::string ourName(const std::string& dgs) {
  static const std::vector<std::pair<std::string, std::string>> prefixes{
      {"timenet.0.", "time_in."},      {"timenet.2.", "time_out."}, {"linear.", "layers."},
      {"gaussian_warp.", "dxyz."},     {"gaussian_rotation.", "drot."}, {"gaussian_scaling.", "dscale."}};
  for (const auto& [from, to] : prefixes)
    if (dgs.rfind(from, 0) == 0) return to + dgs.substr(from.size());
  return {};
}

DeformNet networkFrom(const std::string& file) {
  std::map<std::string, torch::Tensor> sd;
  for (auto& [k, v] : networks::readStateDict(file)) sd[k] = v;
  const DeformNetConfig config = layoutOf(file, sd);
  DeformNet net(config);
  torch::NoGradGuard guard;
  std::map<std::string, torch::Tensor> ours;
  for (auto& p : net->named_parameters()) ours[p.key()] = p.value();
  for (const auto& [key, value] : sd) {
    const std::string name = ourName(key);
    const auto it = ours.find(name);
    if (it == ours.end()) throw FormatError(file, "has '" + key + "', which DGS's deformation network does not");
    if (!it->second.sizes().equals(value.sizes())) {
      char what[256];
      std::snprintf(what, sizeof what, "'%s' is %s; a DGS network %d deep and %d wide has %s there", key.c_str(),
                    shape(value).c_str(), config.layers, config.width, shape(it->second).c_str());
      throw FormatError(file, what);
    }
    it->second.copy_(value.to(torch::kFloat32));
    ours.erase(it);
  }
  if (!ours.empty()) throw FormatError(file, "lacks the parameters of our '" + ours.begin()->first + "'");
  return net;
}

// What cfg_args (a Python Namespace's repr) says of the background.
void readConfig(const fs::path& dir, DgsCheckpoint* c) {
  std::ifstream in(dir / "cfg_args");
  if (!in) return;  // DGS writes it, but the checkpoint does not need it
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::smatch m;
  if (std::regex_search(text, m, std::regex(R"(white_background=(True|False))"))) c->whiteBackground = m[1] == "True";
}

}  // namespace

DgsCheckpoint readDgsCheckpoint(const std::string& dirIn, int iteration) {
  const fs::path dir(dirIn);
  if (!fs::is_directory(dir)) throw FormatError(dirIn, "is not a folder (--import-dgs takes DGS's model folder)");
  const std::vector<int> found = iterations(dir);
  DgsCheckpoint c;
  if (iteration < 0) {
    if (found.empty())
      throw FormatError(dirIn, "has no deform/iteration_N/deform.pth beside point_cloud/iteration_N/point_cloud.ply "
                               "(is it a DGS model folder?)");
    c.iteration = found.back();
  } else {
    if (std::find(found.begin(), found.end(), iteration) == found.end())
      throw FormatError(dirIn, "has no iteration " + std::to_string(iteration) + " with both files (" +
                                   (found.empty() ? std::string("none has") : "it has " + std::to_string(found.back())) + ")");
    c.iteration = iteration;
  }
  readConfig(dir, &c);
  const std::string it = "iteration_" + std::to_string(c.iteration);
  c.pointCloud = (dir / "point_cloud" / it / "point_cloud.ply").string();
  c.deform = (dir / "deform" / it / "deform.pth").string();
  const GaussianCloud cloud = readPly(c.pointCloud);
  if (cloud.size() == 0) throw FormatError(c.pointCloud, "holds no Gaussians");
  DeformModel& m = c.model;
  m.gaussians = CanonicalGaussians::fromCloud(cloud);
  m.net = networkFrom(c.deform);
  // As DGS renders a loaded model: every SH band on, the network always, INRIA's rasterizer.
  m.profile = TrainProfile::paper();
  m.profile.iterations = std::max(1, c.iteration);
  m.profile.warmup = 0;
  m.profile.shDegree = cloud.shDegree;
  m.profile.shIncreaseInterval = 1;
  m.profile.lowPass = 0.3;
  m.profile.network = m.net->config();
  m.iteration = m.profile.iterations;
  m.imported = "DGS " + fs::absolute(dir).lexically_normal().string() + " iteration " + std::to_string(c.iteration);
  return c;
}

ImportResult importDgs(const std::string& dir, int iteration, const TrainOptions& o) {
  ImportResult r;
  r.folder = (fs::path(o.out) / "deform").string();
  const fs::path manifest = fs::path(r.folder) / "model.json";
  if (fs::exists(manifest) && !o.overwrite) {
    const nlohmann::json j = nlohmann::json::parse(std::ifstream(manifest), nullptr, false);
    const std::string was = j.is_object() ? j.value("imported", std::string()) : std::string();
    if (!o.resume)
      throw std::invalid_argument(r.folder + " already holds a model" + (was.empty() ? "" : " (" + was + ")") +
                                  ": --resume keeps it, --overwrite replaces it");
    if (was.empty())
      throw std::invalid_argument(r.folder + " holds a model trained here, not an import: --overwrite replaces it");
    r.checkpoint = readDgsCheckpoint(dir, iteration);
    if (was != r.checkpoint.model.imported)
      throw std::invalid_argument(r.folder + " holds another import (" + was + "): --overwrite replaces it");
    r.kept = true;
    return r;
  }
  r.checkpoint = readDgsCheckpoint(dir, iteration);
  DeformModel& m = r.checkpoint.model;
  m.data = fs::absolute(o.data).lexically_normal().string();
  m.background = o.background;
  m.downscale = o.downscale;
  std::error_code ec;
  fs::create_directories(r.folder, ec);
  if (ec) throw FormatError(r.folder, "cannot create folder: " + ec.message());
  StagedFiles::removeStale(r.folder);
  saveImportedModel(r.folder, m);
  return r;
}

}  // namespace mhg::train
