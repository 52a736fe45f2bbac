#include "mhg/train/deform_trainer.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>

#include "mhg/cli/progress_bar.h"
#include "mhg/scene/format_error.h"
#include "mhg/scene/ply.h"
#include "mhg/splat/image_io.h"
#include "mhg/train/curve_plot.h"
#include "mhg/train/gaussian_adam.h"
#include "mhg/train/image_tensor.h"
#include "mhg/train/losses.h"
#include "mhg/train/memory.h"
#include "staged_files.h"

namespace mhg::train {
namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kModelFormat = 1;

double logLerp(double a, double b, double t) { return std::exp((1 - t) * std::log(a) + t * std::log(b)); }

// 1.1 x the largest distance of a camera from the cameras' centroid, as 3DGS measures scenes.
double cameraExtent(const dataset::Split& split) {
  Vec3 mean = Vec3::Zero();
  for (const auto& v : split.views) mean += v.camera.position();
  mean /= static_cast<double>(split.views.size());
  double r = 0;
  for (const auto& v : split.views) r = std::max(r, (v.camera.position() - mean).norm());
  return 1.1 * std::max(r, 1e-3);
}

int activeDegree(const TrainProfile& p, int iteration) {
  return std::min(p.shDegree, iteration / std::max(1, p.shIncreaseInterval));
}

GaussianTensors withDegree(GaussianTensors g, int degree) {
  g.sh = g.sh.narrow(1, 0, shCoefficients(degree));
  return g;
}

json profileJson(const TrainProfile& p) {
  return {{"name", p.name},
          {"iterations", p.iterations},
          {"warmup", p.warmup},
          {"sh_degree", p.shDegree},
          {"sh_increase_interval", p.shIncreaseInterval},
          {"low_pass", p.lowPass},
          {"network", {{"layers", p.network.layers}, {"width", p.network.width}, {"position_bands", p.network.positionBands},
                       {"time_bands", p.network.timeBands}}}};
}

// The rows of a CSV log up to `iteration`, the last one a checkpoint covers. The file is cut
// back to them: a run stopped after its last checkpoint must not leave iterations that the
// resumed run does again.
std::vector<std::vector<double>> logRowsUpTo(const fs::path& file, int iteration) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::string kept = line + "\n";
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) {
      char* end = nullptr;
      row.push_back(std::strtod(cell.c_str(), &end));
      if (end == cell.c_str()) row.clear();
    }
    if (row.size() < 2 || row[0] > iteration) continue;
    rows.push_back(row);
    kept += line + "\n";
  }
  in.close();
  StagedFiles cut(file.parent_path());
  std::ofstream(cut.path(file.filename().string())) << kept;
  cut.commit();
  return rows;
}

// Side by side: ground truth | prediction.
splat::RenderedImage sideBySide(const torch::Tensor& gt, const torch::Tensor& pred) {
  return toImage(tile({gt, pred}, 1));
}

class Trainer {
 public:
  explicit Trainer(const TrainOptions& o) : o_(o), folder_((fs::path(o.out) / "deform").string()) {
    dataset::ReadOptions ro;
    ro.background = o.background;
    ro.downscale = o.downscale;
    ro.masks = false;
    raster_.background = o.background;
    raster_.lowPass = static_cast<float>(o.profile.lowPass);
    raster_.threads = o.threads;
    train_ = dataset::readSplit(o.data, "train", ro);
    if (fs::exists(fs::path(o.data) / "transforms_val.json")) {
      val_ = dataset::readSplit(o.data, "val", ro);  // a broken one is an error, not a fallback
    } else {
      val_ = train_;
      if (o.progress) std::fprintf(stderr, "%s has no val split: checkpoints score the train split\n", o.data.c_str());
    }
    for (const auto& v : train_.views) targets_.push_back(imageTensor(v.image));
    extent_ = cameraExtent(train_);
    retainFreedMemory();
    if (o.threads > 0) torch::set_num_threads(o.threads);
    else torch::set_num_threads(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  }

  TrainResult run() {
    std::error_code ec;
    fs::create_directories(folder_, ec);
    if (ec) throw FormatError(folder_, "cannot create folder: " + ec.message());
    StagedFiles::removeStale(folder_);
    const TrainProfile& p = o_.profile;
    if (!o_.resume && !o_.overwrite && fs::exists(fs::path(folder_) / "model.json")) {
      const json j = json::parse(std::ifstream(fs::path(folder_) / "model.json"), nullptr, false);
      const bool known = j.is_object() && j.contains("iteration") && j["iteration"].is_number_integer();
      throw std::invalid_argument(folder_ + " already holds a model" +
                                  (known ? " (iteration " + std::to_string(j["iteration"].get<int>()) + ")" : "") +
                                  ": --resume continues it, --overwrite starts over");
    }
    if (o_.resume && fs::exists(fs::path(folder_) / "model.json")) {
      resume();
    } else {
      if (o_.resume && o_.progress)
        std::fprintf(stderr, "nothing to resume in %s (no model.json): starting from iteration 0\n", folder_.c_str());
      g_ = CanonicalGaussians::random(p.initialGaussians, o_.boundsMin, o_.boundsMax, p.shDegree, o_.seed);
      net_ = DeformNet(p.network);
      attachOptimizers();
      resetStats();
      viewRng_.seed(static_cast<unsigned>(o_.seed * 2654435761u));
      std::ofstream(fs::path(folder_) / "log.csv") << "iteration,loss,psnr,gaussians,seconds\n";
      std::ofstream(fs::path(folder_) / "val.csv") << "iteration,psnr,ssim\n";
    }
    bool interrupted = o_.shouldStop && o_.shouldStop(iteration_);
    if (o_.progress && !interrupted) bar_.emplace("", p.iterations, "it", iteration_);
    const auto start = Clock::now() - std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(secondsBefore_));
    double lossSum = 0, psnrSum = 0;
    int window = 0;
    std::ofstream log(fs::path(folder_) / "log.csv", std::ios::app);
    for (; iteration_ < p.iterations && !interrupted;) {
      const int it = ++iteration_;
      schedule(it);
      const size_t k = viewRng_() % train_.views.size();
      const dataset::View& view = train_.views[k];
      const bool deform = it > p.warmup;
      GaussianTensors gt = withDegree(deformed(g_, deform ? net_ : DeformNet(nullptr), view.time), activeDegree(p, it));
      RenderAux aux;
      const torch::Tensor image = rasterize(gt, view.camera, raster_, &aux);
      const torch::Tensor loss = photometricLoss(image, targets_[k], p.ssimWeight);
      adam_.zeroGrad();
      netAdam_->zero_grad();
      loss.backward();
      adam_.step();
      if (deform) netAdam_->step();

      lossSum += loss.item<double>();
      psnrSum += psnr(image.detach(), targets_[k]);
      ++window;
      const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
      if (it % 10 == 0 || it == p.iterations) {
        log << it << "," << lossSum / window << "," << psnrSum / window << "," << g_.size() << "," << seconds << "\n";
        curveLoss_.emplace_back(it, lossSum / window);
        curvePsnr_.emplace_back(it, psnrSum / window);
        lastPsnr_ = psnrSum / window;
        lossSum = psnrSum = 0;
        window = 0;
        log.flush();
      }
      if (bar_) showProgress(it, window ? lossSum / window : curveLoss_.back().second, window ? psnrSum / window : lastPsnr_);
      accumulateStats(it, aux, view.camera);
      interrupted = o_.shouldStop && o_.shouldStop(it);
      if (interrupted || it % p.checkpointInterval == 0 || it == p.iterations) checkpoint(it, seconds);
      // After the checkpoint: it scores the model before an opacity reset, and a resumed run
      // starts by doing this step of the checkpoint's iteration.
      if (!interrupted) densifyOrReset(it);
    }
    bar_.reset();
    TrainResult r;
    r.iterations = iteration_;
    r.gaussians = g_.size();
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    r.trainPsnr = lastPsnr_;
    r.valPsnr = lastVal_.psnr;
    r.valSsim = lastVal_.ssim;
    r.folder = folder_;
    r.interrupted = interrupted && iteration_ < p.iterations;
    return r;
  }

 private:
  void attachOptimizers() {
    const TrainProfile& p = o_.profile;
    adam_.attach(&g_, {p.lrPosition * extent_, p.lrScale, p.lrRotation, p.lrOpacity, p.lrFeature, p.lrFeature / 20});
    netAdam_ = std::make_unique<torch::optim::Adam>(net_->parameters(), torch::optim::AdamOptions(p.lrDeform).eps(1e-15));
  }

  void schedule(int it) {
    const TrainProfile& p = o_.profile;
    const double t = static_cast<double>(it) / p.iterations;
    adam_.setLr(0, logLerp(p.lrPosition, p.lrPositionFinal, t) * extent_);
    const double tn = static_cast<double>(std::max(0, it - p.warmup)) / std::max(1, p.iterations - p.warmup);
    for (auto& group : netAdam_->param_groups())
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(logLerp(p.lrDeform, p.lrDeformFinal, tn));
  }

  void resetStats() {
    gradAccum_ = torch::zeros({g_.size()});
    denom_ = torch::zeros({g_.size()});
  }

  void accumulateStats(int it, const RenderAux& aux, const splat::Camera& cam) {
    if (it > o_.profile.densifyUntil) return;
    torch::NoGradGuard guard;
    // Screen-space gradient in NDC units (pixels x half the image size), as 3DGS thresholds it.
    const torch::Tensor g2 = aux.means2D.grad() * torch::tensor({0.5f * cam.width, 0.5f * cam.height});
    const torch::Tensor norm = g2.norm(2, 1);
    gradAccum_.index_put_({aux.visible}, gradAccum_.index({aux.visible}) + norm.index({aux.visible}));
    denom_.index_put_({aux.visible}, denom_.index({aux.visible}) + 1);
  }

  // Iteration `it`'s changes to the set of Gaussians: densify and prune, reset opacities.
  void densifyOrReset(int it) {
    const TrainProfile& p = o_.profile;
    if (it > p.densifyUntil) return;
    if (it > p.densifyFrom && it % p.densifyInterval == 0) densify(it);
    if (it % p.opacityResetInterval == 0 && it < p.densifyUntil) resetOpacity();
  }

  void densify(int it) {
    torch::NoGradGuard guard;
    const TrainProfile& p = o_.profile;
    const torch::Tensor grads = gradAccum_ / denom_.clamp_min(1);
    const torch::Tensor maxScale = std::get<0>(g_.logScales.exp().max(1));
    torch::Tensor hot = grads >= p.gradThreshold;
    // Respect the Gaussian budget: when too many qualify, the largest gradients go first.
    const int64_t room = std::max<int64_t>(0, p.maxGaussians - g_.size());
    if (hot.sum().item<int64_t>() > room) {
      const int64_t keep = room;
      hot = torch::zeros_like(hot);
      if (keep > 0) hot.index_put_({std::get<1>(grads.topk(keep))}, true);
    }
    const torch::Tensor small = maxScale <= p.percentDense * extent_;
    const torch::Tensor clone = hot & small, split = hot & ~small;

    CanonicalGaussians extra;
    extra.shDegree = g_.shDegree;
    const auto src = g_.all();
    const auto dst = extra.all();
    // Clones: copies. Splits: two samples each from the Gaussian, 1.6x smaller.
    const torch::Tensor si = split.nonzero().squeeze(1);
    const torch::Tensor ci = clone.nonzero().squeeze(1);
    const torch::Tensor s2 = torch::cat({si, si});
    for (size_t k = 0; k < src.size(); ++k) *dst[k] = torch::cat({src[k]->detach().index({ci}), src[k]->detach().index({s2})});
    if (s2.numel() > 0) {
      const int64_t nc = ci.numel();
      const torch::Tensor scales = g_.logScales.detach().index({s2}).exp();
      const torch::Tensor q = g_.rotations.detach().index({s2});
      const torch::Tensor local = torch::randn_like(scales) * scales;
      extra.means.narrow(0, nc, s2.numel()).add_(rotate(q, local));
      extra.logScales.narrow(0, nc, s2.numel()).copy_((scales / 1.6).log());
    }
    // Prune: nearly transparent or huge Gaussians, and the split originals.
    torch::Tensor keep = ~split & (torch::sigmoid(g_.logits.detach().squeeze(1)) >= p.pruneOpacity);
    if (it > p.opacityResetInterval) keep = keep & (maxScale <= 0.1 * extent_);
    adam_.keepAndAppend(keep, extra);
    resetStats();
  }

  // Rotates vectors v (N, 3) by quaternions q (N, 4, w first).
  static torch::Tensor rotate(const torch::Tensor& q, const torch::Tensor& v) {
    const torch::Tensor n = q / q.norm(2, 1, true).clamp_min(1e-12);
    const torch::Tensor w = n.narrow(1, 0, 1), u = n.narrow(1, 1, 3);
    const torch::Tensor t = 2 * torch::cross(u, v, 1);
    return v + w * t + torch::cross(u, t, 1);
  }

  void resetOpacity() {
    torch::NoGradGuard guard;
    g_.logits.clamp_max_(std::log(0.01 / 0.99));
    adam_.resetMoments(3);
  }

  // `loss` and `psnr` are the means since the last logged window.
  void showProgress(int it, double loss, double psnr) {
    char detail[96];
    std::snprintf(detail, sizeof detail, "loss %.4f  PSNR %.2f dB  %lld Gaussians", loss, psnr,
                  static_cast<long long>(g_.size()));
    bar_->update(it, detail);
  }

  void checkpoint(int it, double seconds) {
    DeformModel m;
    m.gaussians = g_;
    m.net = net_;
    m.profile = o_.profile;
    m.iteration = it;
    lastVal_ = evaluate(m, val_, o_.background);
    curveVal_.emplace_back(it, lastVal_.psnr);
    std::ofstream(fs::path(folder_) / "val.csv", std::ios::app) << it << "," << lastVal_.psnr << "," << lastVal_.ssim << "\n";

    const fs::path dir(folder_);
    StagedFiles files(dir);
    torch::save(std::vector<torch::Tensor>{g_.means.detach(), g_.logScales.detach(), g_.rotations.detach(),
                                           g_.logits.detach(), g_.shDc.detach(), g_.shRest.detach()},
                files.path("gaussians.pt"));
    torch::save(net_, files.path("deform.pt"));
    torch::save(adam_.state(), files.path("gaussian_optimizer.pt"));
    torch::save(*netAdam_, files.path("deform_optimizer.pt"));
    torch::save(trainerState(), files.path("trainer_state.pt"));
    writePly(files.path("gaussians.ply"), g_.toCloud());
    const json j = {{"format", kModelFormat},    {"stage", "deform"},          {"iteration", it},
                    {"gaussians", g_.size()},    {"seconds", seconds},         {"extent", extent_},
                    {"profile", profileJson(o_.profile)},
                    {"sh_degree_active", activeDegree(o_.profile, it)},
                    {"val", {{"psnr", lastVal_.psnr}, {"ssim", lastVal_.ssim}}},
                    {"data", fs::absolute(o_.data).string()},
                    {"background", {o_.background.x(), o_.background.y(), o_.background.z()}},
                    {"downscale", o_.downscale}};
    std::ofstream(files.path("model.json")) << j.dump(2) << "\n";
    files.commit();

    // A preview (ground truth | prediction on the first val view) and the curves.
    torch::NoGradGuard guard;
    const dataset::View& v = val_.views.front();
    const torch::Tensor pred = rasterize(m.at(v.time), v.camera, raster_);
    char name[40];
    std::snprintf(name, sizeof name, "preview_%06d.png", it);
    splat::writePng((dir / name).string(), sideBySide(imageTensor(v.image), pred));
    writeCurvePlot((dir / "curve.png").string(), "deformable Gaussians: training loss and PSNR",
                   {{"val PSNR dB", Vec3f(0.1f, 0.6f, 0.2f), curveVal_, false},
                    {"train PSNR dB", Vec3f(0.2f, 0.4f, 0.9f), curvePsnr_, false},
                    {"loss", Vec3f(0.85f, 0.3f, 0.2f), curveLoss_, true}});
    if (bar_) {
      char line[96];
      std::snprintf(line, sizeof line, "checkpoint %d: val PSNR %.2f dB, SSIM %.3f -> ", it, lastVal_.psnr, lastVal_.ssim);
      bar_->note(line + folder_);
    }
  }

  void resume() {
    DeformModel m = loadDeformModel(folder_);
    if (m.profile.name != o_.profile.name)
      throw FormatError(folder_, "was trained with profile '" + m.profile.name + "', not '" + o_.profile.name + "'");
    // As the rasterizer uses it: older models saved INRIA's 0.3f widened to double.
    if (static_cast<float>(m.profile.lowPass) != static_cast<float>(o_.profile.lowPass)) {
      char what[96];
      std::snprintf(what, sizeof what, "was trained with low_pass=%g, not %g (add --set low_pass=%g)", m.profile.lowPass,
                    o_.profile.lowPass, m.profile.lowPass);
      throw FormatError(folder_, what);
    }
    if (m.background != o_.background || m.downscale != o_.downscale) {
      char what[160];
      std::snprintf(what, sizeof what,
                    "was trained over background %g,%g,%g at downscale %d (add --background %g,%g,%g --downscale %d)",
                    m.background.x(), m.background.y(), m.background.z(), m.downscale, m.background.x(),
                    m.background.y(), m.background.z(), m.downscale);
      throw FormatError(folder_, what);
    }
    g_ = m.gaussians;
    net_ = m.net;
    iteration_ = m.iteration;
    attachOptimizers();
    try {
      std::vector<torch::Tensor> s;
      torch::load(s, (fs::path(folder_) / "gaussian_optimizer.pt").string());
      adam_.setState(s);
      torch::load(*netAdam_, (fs::path(folder_) / "deform_optimizer.pt").string());
    } catch (const c10::Error& e) {
      throw FormatError(folder_, std::string("cannot read the optimizer states: ") + e.what_without_backtrace());
    } catch (const std::invalid_argument& e) {
      throw FormatError((fs::path(folder_) / "gaussian_optimizer.pt").string(), e.what());
    }
    const json j = json::parse(std::ifstream(fs::path(folder_) / "model.json"));
    secondsBefore_ = j.value("seconds", 0.0);
    restoreTrainerState();
    // The curves so far, from the logs.
    for (const auto& row : logRowsUpTo(fs::path(folder_) / "log.csv", iteration_)) {
      if (row.size() < 3) continue;
      curveLoss_.emplace_back(row[0], row[1]);
      curvePsnr_.emplace_back(row[0], row[2]);
      lastPsnr_ = row[2];
    }
    for (const auto& row : logRowsUpTo(fs::path(folder_) / "val.csv", iteration_)) curveVal_.emplace_back(row[0], row[1]);
    densifyOrReset(iteration_);
    if (o_.progress) std::fprintf(stderr, "resuming %s at iteration %d (%lld Gaussians)\n", folder_.c_str(), iteration_,
                                  static_cast<long long>(g_.size()));
  }

  // What a resumed run needs to go on as this one would: the densification statistics and
  // both random streams (the views' order, LibTorch's for splitting).
  std::vector<torch::Tensor> trainerState() {
    std::ostringstream rng;
    rng << viewRng_;
    const std::string text = rng.str();
    torch::Tensor generator;
    {
      at::Generator g = at::detail::getDefaultCPUGenerator();
      std::lock_guard<std::mutex> lock(g.mutex());
      generator = g.get_state();
    }
    return {gradAccum_, denom_, generator,
            torch::from_blob(const_cast<char*>(text.data()), {static_cast<int64_t>(text.size())}, torch::kUInt8).clone()};
  }

  void restoreTrainerState() {
    const fs::path file = fs::path(folder_) / "trainer_state.pt";
    if (!fs::exists(file)) {  // a checkpoint from before it was saved: fresh statistics and streams
      resetStats();
      viewRng_.seed(static_cast<unsigned>(o_.seed * 2654435761u + iteration_));
      return;
    }
    std::vector<torch::Tensor> s;
    try {
      torch::load(s, file.string());
    } catch (const c10::Error& e) {
      throw FormatError(file.string(), std::string("cannot read it: ") + e.what_without_backtrace());
    }
    if (s.size() != 4 || s[0].numel() != g_.size() || s[1].numel() != g_.size() || s[3].scalar_type() != torch::kUInt8)
      throw FormatError(file.string(), "does not match the checkpoint's Gaussians");
    gradAccum_ = s[0];
    denom_ = s[1];
    {
      at::Generator g = at::detail::getDefaultCPUGenerator();
      std::lock_guard<std::mutex> lock(g.mutex());
      g.set_state(s[2]);
    }
    const torch::Tensor bytes = s[3].contiguous();
    std::istringstream rng(std::string(reinterpret_cast<const char*>(bytes.data_ptr<uint8_t>()), bytes.numel()));
    rng >> viewRng_;
    if (!rng) throw FormatError(file.string(), "holds no random-stream state");
  }

  TrainOptions o_;
  std::string folder_;
  dataset::Split train_, val_;
  std::vector<torch::Tensor> targets_;
  RasterOptions raster_;  // the background and low-pass it trains with
  double extent_ = 1;
  CanonicalGaussians g_;
  DeformNet net_{nullptr};
  GaussianAdam adam_;
  std::unique_ptr<torch::optim::Adam> netAdam_;
  torch::Tensor gradAccum_, denom_;
  int iteration_ = 0;
  double secondsBefore_ = 0, lastPsnr_ = 0;
  SplitScore lastVal_;
  std::vector<std::pair<double, double>> curveLoss_, curvePsnr_, curveVal_;
  std::optional<cli::ProgressBar> bar_;
  std::mt19937 viewRng_;  // which training view each iteration takes
};

}  // namespace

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

TrainResult trainDeform(const TrainOptions& options) { return Trainer(options).run(); }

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

SplitScore evaluate(const DeformModel& model, const dataset::Split& split, const Vec3f& background,
                    const std::function<void(size_t, const torch::Tensor&)>& onView) {
  torch::NoGradGuard guard;
  RasterOptions options;
  options.background = background;
  options.lowPass = static_cast<float>(model.profile.lowPass);
  SplitScore s;
  for (size_t k = 0; k < split.views.size(); ++k) {
    const dataset::View& v = split.views[k];
    const torch::Tensor pred = rasterize(model.at(v.time), v.camera, options).clamp(0, 1);
    const torch::Tensor gt = imageTensor(v.image);
    s.viewPsnr.push_back(psnr(pred, gt));
    s.viewSsim.push_back(ssim(pred, gt).item<double>());
    s.psnr += s.viewPsnr.back() / split.views.size();
    s.ssim += s.viewSsim.back() / split.views.size();
    if (onView) onView(k, pred);
  }
  return s;
}

}  // namespace mhg::train
