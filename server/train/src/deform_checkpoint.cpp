#include "mhg/train/deform_checkpoint.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "mhg/scene/format_error.h"
#include "mhg/scene/ply.h"
#include "staged_files.h"

namespace mhg::train {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kModelFormat = 1;

json profileJson(const TrainProfile& p) {
  return {{"name", p.name},
          {"iterations", p.iterations},
          {"warmup", p.warmup},
          {"sh_degree", p.shDegree},
          {"sh_increase_interval", p.shIncreaseInterval},
          {"low_pass", p.lowPass},
          {"random_background", p.randomBackground},
          {"network",
           {{"layers", p.network.layers},
            {"width", p.network.width},
            {"position_bands", p.network.positionBands},
            {"time_bands", p.network.timeBands},
            {"time_net", {p.network.timeNetWidth, p.network.timeNetOutputs}},
            {"skip_order", p.network.encodingsFirstAtSkip ? "encodings_first" : "encodings_last"},
            {"scale_offset", p.network.linearScaleOffset ? "linear" : "log"}}}};
}

// The model's own files (not the training state) staged into `files`, and the fields of
// model.json that describe it.
json stageModel(StagedFiles& files, const DeformModel& m) {
  const CanonicalGaussians& g = m.gaussians;
  torch::save(std::vector<torch::Tensor>{g.means.detach(), g.logScales.detach(), g.rotations.detach(),
                                         g.logits.detach(), g.shDc.detach(), g.shRest.detach()},
              files.path("gaussians.pt"));
  torch::save(m.net, files.path("deform.pt"));
  writePly(files.path("gaussians.ply"), g.toCloud());
  return {{"format", kModelFormat},
          {"stage", "deform"},
          {"iteration", m.iteration},
          {"gaussians", g.size()},
          {"profile", profileJson(m.profile)},
          {"sh_degree_active", activeDegree(m.profile, m.iteration)},
          {"data", m.data},
          {"background", {m.background.x(), m.background.y(), m.background.z()}},
          {"downscale", m.downscale}};
}

void writeManifest(StagedFiles& files, const json& j) {
  std::ofstream(files.path("model.json")) << j.dump(2) << "\n";
  files.commit();
}

}  // namespace

int activeDegree(const TrainProfile& p, int iteration) {
  return std::min(p.shDegree, iteration / std::max(1, p.shIncreaseInterval));
}

GaussianTensors DeformModel::at(double t) const {
  const bool deform = net && iteration > profile.warmup;
  return withDegree(deformed(gaussians, deform ? net : DeformNet(nullptr), t), activeDegree(profile, iteration));
}

GaussianCloud DeformModel::cloudAt(double t) const {
  torch::NoGradGuard guard;
  const GaussianTensors g = at(t);
  CanonicalGaussians c;
  c.shDegree = gaussians.shDegree;
  c.means = g.means;
  c.logScales = g.scales.log();
  c.rotations = g.rotations / g.rotations.norm(2, 1, true).clamp_min(1e-12);
  c.logits = gaussians.logits;  // the deformation leaves opacity alone
  torch::Tensor sh = torch::zeros({g.sh.size(0), shCoefficients(c.shDegree), 3});
  sh.narrow(1, 0, g.sh.size(1)).copy_(g.sh);
  c.shDc = sh.narrow(1, 0, 1);
  c.shRest = sh.narrow(1, 1, sh.size(1) - 1);
  return c.toCloud();
}

void saveCheckpoint(const std::string& folder, const DeformModel& m, const CheckpointState& s) {
  StagedFiles files{fs::path(folder)};
  json j = stageModel(files, m);
  torch::save(s.gaussianOptimizer, files.path("gaussian_optimizer.pt"));
  torch::save(*s.networkOptimizer, files.path("deform_optimizer.pt"));
  torch::save(s.trainer, files.path("trainer_state.pt"));
  j["seconds"] = s.seconds;
  j["extent"] = s.extent;
  j["val"] = {{"psnr", s.valPsnr}, {"ssim", s.valSsim}};
  writeManifest(files, j);
}

void saveImportedModel(const std::string& folder, const DeformModel& m) {
  StagedFiles files{fs::path(folder)};
  json j = stageModel(files, m);
  j["imported"] = m.imported;
  writeManifest(files, j);
}

ResumedState loadCheckpointState(const std::string& folder, GaussianAdam& gaussianOptimizer,
                                 torch::optim::Adam& networkOptimizer) {
  const fs::path dir(folder);
  try {
    std::vector<torch::Tensor> s;
    torch::load(s, (dir / "gaussian_optimizer.pt").string());
    gaussianOptimizer.setState(s);
    torch::load(networkOptimizer, (dir / "deform_optimizer.pt").string());
  } catch (const c10::Error& e) {
    throw FormatError(folder, std::string("cannot read the optimizer states: ") + e.what_without_backtrace());
  } catch (const std::invalid_argument& e) {
    throw FormatError((dir / "gaussian_optimizer.pt").string(), e.what());
  }
  ResumedState r;
  const json j = json::parse(std::ifstream(dir / "model.json"));
  r.seconds = j.value("seconds", 0.0);
  const fs::path file = dir / "trainer_state.pt";
  if (!fs::exists(file)) return r;  // a checkpoint from before it was saved
  try {
    torch::load(r.trainer, file.string());
  } catch (const c10::Error& e) {
    throw FormatError(file.string(), std::string("cannot read it: ") + e.what_without_backtrace());
  }
  return r;
}

DeformModel loadDeformModel(const std::string& dirIn) {
  fs::path dir(dirIn);
  if (!fs::exists(dir / "model.json") && fs::exists(dir / "deform" / "model.json")) dir /= "deform";
  const fs::path file = dir / "model.json";
  std::ifstream in(file);
  if (!in) throw FormatError(file.string(), "missing (is " + dirIn + " a trained model?)");
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw FormatError(file.string(), std::string("bad JSON: ") + e.what());
  }
  DeformModel m;
  try {
    if (j.at("format").get<int>() != kModelFormat) throw FormatError(file.string(), "unsupported format version");
    const json& p = j.at("profile");
    m.profile = TrainProfile::named(p.at("name").get<std::string>());
    m.profile.iterations = p.at("iterations");
    m.profile.warmup = p.at("warmup");
    m.profile.shDegree = p.at("sh_degree");
    m.profile.shIncreaseInterval = p.at("sh_increase_interval");
    m.profile.lowPass = p.value("low_pass", TrainProfile{}.lowPass);  // models before it was a setting
    const json& n = p.at("network");
    m.profile.network = {n.at("layers"), n.at("width"), n.at("position_bands"), n.at("time_bands")};
    // Models from before the imported layouts are ours.
    const std::vector<int> timeNet = n.value("time_net", std::vector<int>{0, 30});
    if (timeNet.size() != 2 || timeNet[0] < 0 || timeNet[1] < 1)
      throw FormatError(file.string(), "profile.network.time_net is not [width >= 0, outputs >= 1]");
    m.profile.network.timeNetWidth = timeNet[0];
    m.profile.network.timeNetOutputs = timeNet[1];
    const std::string skip = n.value("skip_order", "encodings_last"), scale = n.value("scale_offset", "log");
    if (skip != "encodings_last" && skip != "encodings_first")
      throw FormatError(file.string(), "profile.network.skip_order is not encodings_last or encodings_first");
    if (scale != "log" && scale != "linear")
      throw FormatError(file.string(), "profile.network.scale_offset is not log or linear");
    m.profile.network.encodingsFirstAtSkip = skip == "encodings_first";
    m.profile.network.linearScaleOffset = scale == "linear";
    m.imported = j.value("imported", std::string());
    m.iteration = j.at("iteration");
    // How it was trained, for scoring it the same way (older models: black, full size).
    m.data = j.value("data", std::string());
    const std::vector<float> bg = j.value("background", std::vector<float>{0, 0, 0});
    if (bg.size() != 3) throw FormatError(file.string(), "background is not [r, g, b]");
    m.background = Vec3f(bg[0], bg[1], bg[2]);
    m.downscale = j.value("downscale", 1);
    if (m.downscale < 1) throw FormatError(file.string(), "downscale is below 1");
    m.profile.validate();
  } catch (const json::exception& e) {
    throw FormatError(file.string(), std::string("missing or bad field: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw FormatError(file.string(), e.what());
  }
  try {
    std::vector<torch::Tensor> t;
    torch::load(t, (dir / "gaussians.pt").string());
    if (t.size() != 6) throw FormatError((dir / "gaussians.pt").string(), "expected 6 tensors");
    m.gaussians = {t[0], t[1], t[2], t[3], t[4], t[5], m.profile.shDegree};
    const int64_t N = t[0].size(0);
    for (const auto& x : t)
      if (x.size(0) != N) throw FormatError((dir / "gaussians.pt").string(), "tensors disagree on the Gaussian count");
    if (t[5].size(1) != shCoefficients(m.profile.shDegree) - 1)
      throw FormatError((dir / "gaussians.pt").string(), "SH coefficients do not match the profile's degree");
    m.net = DeformNet(m.profile.network);
    torch::load(m.net, (dir / "deform.pt").string());
  } catch (const c10::Error& e) {
    throw FormatError(dir.string(), std::string("cannot read the saved tensors: ") + e.what_without_backtrace());
  }
  return m;
}

}  // namespace mhg::train
