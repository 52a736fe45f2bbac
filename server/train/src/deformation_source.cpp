#include "mhg/train/deformation_source.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "mhg/bundle/model_bundle.h"
#include "mhg/scene/format_error.h"
#include "mhg/splat/rasterizer.h"
#include "mhg/train/deform_checkpoint.h"

namespace mhg::train {
namespace fs = std::filesystem;

namespace {

class LearnedSource : public DeformationSource {
 public:
  explicit LearnedSource(const std::string& out) : model_(loadDeformModel(out)), folder_(out) {
    DeformModel still = model_;  // the canonical Gaussians: the model without its network
    still.net = DeformNet(nullptr);
    canonical_ = still.cloudAt(0);
  }
  const GaussianCloud& canonical() const override { return canonical_; }
  DeformedState at(double t) const override {
    const GaussianCloud c = model_.cloudAt(t);
    DeformedState s;
    s.positions.resize(c.size());
    s.rotations.resize(c.size());
    for (size_t i = 0; i < c.size(); ++i) {
      s.positions[i] = c.position(i);
      const float* r = &c.rotations[4 * i];
      s.rotations[i] = Quatf(r[0], r[1], r[2], r[3]).normalized();
    }
    return s;
  }
  std::string description() const override {
    return folder_ + "/deform (iteration " + std::to_string(model_.iteration) + ")";
  }
  float lowPass() const override { return static_cast<float>(model_.profile.lowPass); }

 private:
  DeformModel model_;
  std::string folder_;
  GaussianCloud canonical_;
};

class GroundTruthSource : public DeformationSource {
 public:
  explicit GroundTruthSource(const std::string& data) : dir_((fs::path(data) / "gt").string()) {
    if (!fs::is_directory(dir_))
      throw FormatError(dir_, "is not there: --deform-source gt needs a dataset made by mhg-synth");
    canonical_ = readBundle(dir_).cloud;
    const std::string jsonFile = (fs::path(dir_) / "trajectories.json").string();
    std::ifstream in(jsonFile);
    if (!in) throw FormatError(jsonFile, "cannot open");
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object()) throw FormatError(jsonFile, "is not a JSON object");
    const std::vector<std::string> channels{"x", "y", "z", "qw", "qx", "qy", "qz"};
    if (!j.contains("channels") || j["channels"] != channels)
      throw FormatError(jsonFile, "channels are not [x, y, z, qw, qx, qy, qz] (made by an older mhg-synth?)");
    if (!j.contains("gaussians") || !j["gaussians"].is_number_unsigned() ||
        j["gaussians"].get<size_t>() != canonical_.size())
      throw FormatError(jsonFile, "gaussians is not " + std::to_string(canonical_.size()) + ", the bundle's count");
    if (!j.contains("times") || !j["times"].is_array() || j["times"].size() < 2)
      throw FormatError(jsonFile, "times is not a list of at least two");
    for (const auto& t : j["times"]) {
      if (!t.is_number() || !(t.get<double>() >= 0 && t.get<double>() <= 1) ||
          (!times_.empty() && !(t.get<double>() > times_.back())))
        throw FormatError(jsonFile, "times are not increasing within [0, 1]");
      times_.push_back(t.get<double>());
    }
    const std::string dataFile = (fs::path(dir_) / "trajectories.f32").string();
    const size_t n = canonical_.size(), floats = times_.size() * n * 7;
    std::error_code ec;
    const auto bytes = fs::file_size(dataFile, ec);
    if (ec) throw FormatError(dataFile, "cannot open");
    if (bytes != floats * sizeof(float))
      throw FormatError(dataFile, "holds " + std::to_string(bytes) + " bytes, not the " +
                                      std::to_string(floats * sizeof(float)) + " of " + std::to_string(times_.size()) +
                                      " times of " + std::to_string(n) + " Gaussians");
    rows_.resize(floats);
    std::ifstream f(dataFile, std::ios::binary);
    f.read(reinterpret_cast<char*>(rows_.data()), static_cast<std::streamsize>(floats * sizeof(float)));
    if (!f) throw FormatError(dataFile, "cannot be read");
    for (float v : rows_)
      if (!std::isfinite(v)) throw FormatError(dataFile, "holds a non-finite value");
  }
  const GaussianCloud& canonical() const override { return canonical_; }
  DeformedState at(double t) const override {
    t = std::clamp(t, times_.front(), times_.back());
    const size_t k = std::min<size_t>(
        static_cast<size_t>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()), times_.size() - 1);
    const size_t a = k - 1;
    const float w = static_cast<float>((t - times_[a]) / (times_[k] - times_[a]));
    const size_t n = canonical_.size();
    DeformedState s;
    s.positions.resize(n);
    s.rotations.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const float* p = &rows_[(a * n + i) * 7];
      const float* q = &rows_[(k * n + i) * 7];
      s.positions[i] = (1 - w) * Vec3f(p[0], p[1], p[2]) + w * Vec3f(q[0], q[1], q[2]);
      const Quatf qa(p[3], p[4], p[5], p[6]), qb(q[3], q[4], q[5], q[6]);
      s.rotations[i] = qa.normalized().slerp(w, qb.normalized()).normalized();
    }
    return s;
  }
  std::string description() const override { return dir_ + " (ground truth, " + std::to_string(times_.size()) + " times)"; }
  float lowPass() const override { return splat::kLowPass; }  // mhg-synth draws with the rasterizer's default

 private:
  std::string dir_;
  GaussianCloud canonical_;
  std::vector<double> times_;
  std::vector<float> rows_;  // [time][gaussian][x y z qw qx qy qz]
};

}  // namespace

double translationRange(const DeformationSource& source, int times) {
  double T = 0;
  for (int k = 0; k < times; ++k)
    T = std::max(T, largestDisplacement(source.canonical(), source.at(times > 1 ? static_cast<double>(k) / (times - 1) : 0.0).positions));
  return T;
}

std::unique_ptr<DeformationSource> openLearnedSource(const std::string& out) {
  const fs::path manifest = fs::path(out) / "deform" / "model.json";
  if (!fs::exists(manifest))
    throw FormatError(manifest.string(), "missing: the hierarchy stages read a finished deform stage (run --stages "
                                         "deform first, or take --deform-source gt)");
  return std::make_unique<LearnedSource>(out);
}

std::unique_ptr<DeformationSource> openGroundTruthSource(const std::string& data) {
  return std::make_unique<GroundTruthSource>(data);
}

}  // namespace mhg::train
