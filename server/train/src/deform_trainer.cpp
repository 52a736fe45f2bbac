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
#include "mhg/imaging/png.h"
#include "mhg/scene/format_error.h"
#include "mhg/train/densification.h"
#include "mhg/train/evaluation.h"
#include "mhg/train/gaussian_adam.h"
#include "mhg/train/image_tensor.h"
#include "mhg/train/losses.h"
#include "mhg/train/memory.h"
#include "staged_files.h"
#include "training_log.h"

namespace mhg::train {
namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

double cameraExtent(const dataset::Split& split) {
  Vec3 mean = Vec3::Zero();
  for (const auto& v : split.views) mean += v.camera.position();
  mean /= static_cast<double>(split.views.size());
  double r = 0;
  for (const auto& v : split.views) r = std::max(r, (v.camera.position() - mean).norm());
  return 1.1 * std::max(r, 1e-3);
}

namespace {

// Side by side: ground truth | prediction.
Image sideBySide(const torch::Tensor& gt, const torch::Tensor& pred) { return toImage(tile({gt, pred}, 1)); }

class Trainer {
 public:
  explicit Trainer(const TrainOptions& o) : o_(o), folder_((fs::path(o.out) / "deform").string()), log_(folder_) {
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
    for (const auto& v : train_.views) {
      targets_.push_back(imageTensor(v.image));
      if (o.profile.randomBackground > 0) masks_.push_back(backgroundMasks(targets_.back(), o.background));
    }
    const int planned = o_.profile.iterationsFor(train_.views.size());
    if (planned != o_.profile.iterations && o.progress)
      std::fprintf(stderr, "%d iterations: %g passes over %zu training views (min_passes)\n", planned,
                   o_.profile.minPasses, train_.views.size());
    o_.profile.iterations = planned;
    extent_ = cameraExtent(train_);
    densification_.emplace(o.profile, extent_);
    retainFreedMemory();
    useThreads(o.threads);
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
      densification_->reset(g_.size());
      viewRng_.seed(static_cast<unsigned>(o_.seed * 2654435761u));
      log_.start();
    }
    bool interrupted = o_.shouldStop && o_.shouldStop(iteration_);
    if (o_.progress && !interrupted) bar_.emplace("", p.iterations, "it", iteration_);
    const auto start =
        Clock::now() - std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(secondsBefore_));
    double lossSum = 0, psnrSum = 0;
    int window = 0;
    for (; iteration_ < p.iterations && !interrupted;) {
      const int it = ++iteration_;
      schedule(it);
      const size_t k = viewRng_() % train_.views.size();
      const dataset::View& view = train_.views[k];
      const bool deform = it > p.warmup;
      GaussianTensors gt = withDegree(deformed(g_, deform ? net_ : DeformNet(nullptr), view.time), activeDegree(p, it));
      RenderAux aux;
      RasterOptions raster = raster_;
      const bool recomposite =
          p.randomBackground > 0 && std::uniform_real_distribution<double>()(viewRng_) < p.randomBackground;
      if (recomposite) {
        std::uniform_real_distribution<float> unit;
        for (int c = 0; c < 3; ++c) raster.background[c] = unit(viewRng_);  // in order: the stream is saved
      }
      const torch::Tensor image = rasterize(gt, view.camera, raster, &aux);
      torch::Tensor target = targets_[k];
      if (recomposite) target = recomposited(target, masks_[k], raster.background, image);
      torch::Tensor loss = photometricLoss(image, target, p.ssimWeight);
      if (p.opacityReg > 0 && it <= p.densifyUntil) loss = loss + p.opacityReg * torch::sigmoid(g_.logits).mean();
      if (deform && p.timeSmoothness > 0) {
        const torch::Tensor at =
            torch::randint(g_.size(), {std::min<int64_t>(p.timeSmoothnessPoints, g_.size())}, torch::kInt64);
        const double step = 1.0 / static_cast<double>(std::max<size_t>(train_.views.size(), 2));
        loss =
            loss + p.timeSmoothness * timeJerk(net_, g_.means.detach().index_select(0, at), view.time, step, extent_);
      }
      adam_.zeroGrad();
      netAdam_->zero_grad();
      loss.backward();
      adam_.step();
      if (deform) netAdam_->step();

      lossSum += loss.item<double>();
      psnrSum += psnr(image.detach(), target);
      ++window;
      const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
      if (it % 10 == 0 || it == p.iterations) {
        log_.record(it, lossSum / window, psnrSum / window, g_.size(), seconds);
        lossSum = psnrSum = 0;
        window = 0;
      }
      if (bar_)
        showProgress(it, window ? lossSum / window : log_.lastLoss(), window ? psnrSum / window : log_.lastPsnr());
      densification_->observe(it, aux, view.camera);
      interrupted = o_.shouldStop && o_.shouldStop(it);
      if (interrupted || it % p.checkpointInterval == 0 || it == p.iterations) checkpoint(it, seconds);
      // After the checkpoint: it scores the model before an opacity reset, and a resumed run
      // starts by doing this step of the checkpoint's iteration.
      if (!interrupted) densification_->step(it, g_, adam_);
    }
    bar_.reset();
    TrainResult r;
    r.iterations = iteration_;
    r.planned = p.iterations;
    r.gaussians = g_.size();
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    r.trainPsnr = log_.lastPsnr();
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
    netAdam_ =
        std::make_unique<torch::optim::Adam>(net_->parameters(), torch::optim::AdamOptions(p.lrDeform).eps(1e-15));
  }

  void schedule(int it) {
    const TrainProfile& p = o_.profile;
    const double t = static_cast<double>(it) / p.iterations;
    adam_.setLr(0, logLerp(p.lrPosition, p.lrPositionFinal, t) * extent_);
    const double tn = static_cast<double>(std::max(0, it - p.warmup)) / std::max(1, p.iterations - p.warmup);
    for (auto& group : netAdam_->param_groups())
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(logLerp(p.lrDeform, p.lrDeformFinal, tn));
  }

  // `loss` and `psnr` are the means since the last logged window.
  void showProgress(int it, double loss, double psnr) {
    char detail[96];
    std::snprintf(detail, sizeof detail, "loss %.4f  PSNR %.2f dB  %lld Gaussians", loss, psnr,
                  static_cast<long long>(g_.size()));
    bar_->update(it, detail);
  }

  DeformModel model(int it) const {
    DeformModel m;
    m.gaussians = g_;
    m.net = net_;
    m.profile = o_.profile;
    m.iteration = it;
    m.data = fs::absolute(o_.data).string();
    m.background = o_.background;
    m.downscale = o_.downscale;
    return m;
  }

  void checkpoint(int it, double seconds) {
    const DeformModel m = model(it);
    lastVal_ = evaluate(m, val_, o_.background);
    log_.recordVal(it, lastVal_.psnr, lastVal_.ssim);
    CheckpointState state;
    state.seconds = seconds;
    state.extent = extent_;
    state.valPsnr = lastVal_.psnr;
    state.valSsim = lastVal_.ssim;
    state.gaussianOptimizer = adam_.state();
    state.networkOptimizer = netAdam_.get();
    state.trainer = trainerState();
    saveCheckpoint(folder_, m, state);

    // A preview (ground truth | prediction on the first val view) and the curves.
    torch::NoGradGuard guard;
    const dataset::View& v = val_.views.front();
    const torch::Tensor pred = rasterize(m.at(v.time), v.camera, raster_);
    char name[40];
    std::snprintf(name, sizeof name, "preview_%06d.png", it);
    writePng((fs::path(folder_) / name).string(), sideBySide(imageTensor(v.image), pred));
    log_.plot("deformable Gaussians: training loss and PSNR");
    if (bar_) {
      char line[96];
      std::snprintf(line, sizeof line, "checkpoint %d: val PSNR %.2f dB, SSIM %.3f -> ", it, lastVal_.psnr,
                    lastVal_.ssim);
      bar_->note(line + folder_);
    }
  }

  void resume() {
    DeformModel m = loadDeformModel(folder_);
    if (!m.imported.empty())
      throw FormatError(folder_, "was imported (" + m.imported +
                                     ") and holds no training state to resume; --overwrite trains a new model there");
    if (m.profile.name != o_.profile.name)
      throw FormatError(folder_, "was trained with profile '" + m.profile.name + "', not '" + o_.profile.name + "'");
    // As the rasterizer uses it: older models saved INRIA's 0.3f widened to double.
    if (static_cast<float>(m.profile.lowPass) != static_cast<float>(o_.profile.lowPass)) {
      char what[96];
      std::snprintf(what, sizeof what, "was trained with low_pass=%g, not %g (add --set low_pass=%g)",
                    m.profile.lowPass, o_.profile.lowPass, m.profile.lowPass);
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
    const ResumedState state = loadCheckpointState(folder_, adam_, *netAdam_);
    secondsBefore_ = state.seconds;
    restoreTrainerState(state.trainer);
    log_.resumeAt(iteration_);
    densification_->step(iteration_, g_, adam_);
    if (o_.progress)
      std::fprintf(stderr, "resuming %s at iteration %d (%lld Gaussians)\n", folder_.c_str(), iteration_,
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
    std::vector<torch::Tensor> s = densification_->state();
    s.push_back(generator);
    s.push_back(
        torch::from_blob(const_cast<char*>(text.data()), {static_cast<int64_t>(text.size())}, torch::kUInt8).clone());
    return s;
  }

  void restoreTrainerState(const std::vector<torch::Tensor>& s) {
    const std::string file = (fs::path(folder_) / "trainer_state.pt").string();
    if (s.empty()) {  // a checkpoint from before it was saved: fresh statistics and streams
      densification_->reset(g_.size());
      viewRng_.seed(static_cast<unsigned>(o_.seed * 2654435761u + iteration_));
      return;
    }
    if (s.size() != 4 || s[3].scalar_type() != torch::kUInt8 || !densification_->restore({s[0], s[1]}, g_.size()))
      throw FormatError(file, "does not match the checkpoint's Gaussians");
    {
      at::Generator g = at::detail::getDefaultCPUGenerator();
      std::lock_guard<std::mutex> lock(g.mutex());
      g.set_state(s[2]);
    }
    const torch::Tensor bytes = s[3].contiguous();
    std::istringstream rng(std::string(reinterpret_cast<const char*>(bytes.data_ptr<uint8_t>()), bytes.numel()));
    rng >> viewRng_;
    if (!rng) throw FormatError(file, "holds no random-stream state");
  }

  TrainOptions o_;
  std::string folder_;
  TrainingLog log_;
  dataset::Split train_, val_;
  std::vector<torch::Tensor> targets_;
  std::vector<BackgroundMasks> masks_;  // per view, with random_background only
  RasterOptions raster_;                // the background and low-pass it trains with
  double extent_ = 1;
  CanonicalGaussians g_;
  DeformNet net_{nullptr};
  GaussianAdam adam_;
  std::unique_ptr<torch::optim::Adam> netAdam_;
  std::optional<Densification> densification_;
  int iteration_ = 0;
  double secondsBefore_ = 0;
  SplitScore lastVal_;
  std::optional<cli::ProgressBar> bar_;
  std::mt19937 viewRng_;  // which training view each iteration takes
};

}  // namespace

TrainResult trainDeform(const TrainOptions& options) { return Trainer(options).run(); }

}  // namespace mhg::train
