// The decomposition stage (paper Sec. 3.3): the initial hierarchy's node networks and its
// Gaussians trained on the images. Decided where the paper is silent (docs/ARCHITECTURE.md):
// - the photometric loss renders the Gaussians moved by the per-node motion, each node's
//   networks evaluated at its anchor: what the server serves, so what is trained is what
//   people see, and a step costs one network pass per node, not one per Gaussian and node;
// - the regularisers read the networks at a fresh sample of reg_points Gaussians per node each
//   iteration (the per-Gaussian predictions of Eq. 6-8); L_T is what keeps a node's network
//   near-constant over its Gaussians, so per-Gaussian and per-node evaluation agree;
// - an epoch is one pass over the training views: L_S is added every `views` iterations;
// - the Gaussians keep training (no densification): positions from 10x the deform stage's final
//   rate down to it, the other rates as the deform stage's, so the canonical shapes can take up
//   what the deformation field did non-rigidly inside a part.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>

#include "mhg/cli/progress_bar.h"
#include "mhg/dataset/dnerf.h"
#include "mhg/hierarchy/dot.h"
#include "mhg/networks/hierarchy_motion.h"
#include "mhg/networks/model.h"
#include "mhg/scene/format_error.h"
#include "mhg/train/deform_model.h"
#include "mhg/train/deform_trainer.h"
#include "mhg/train/gaussian_adam.h"
#include "mhg/train/hierarchy_losses.h"
#include "mhg/train/hierarchy_stages.h"
#include "mhg/train/image_tensor.h"
#include "mhg/train/losses.h"
#include "mhg/train/memory.h"
#include "mhg/train/rasterize.h"
#include "mhg/train/bundle_evaluation.h"
#include "stage_folder.h"
#include "training_log.h"

namespace mhg::train {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kProgress = "progress.json";  // an interrupted stage's iteration

float bundleLowPass(const networks::Model& m) {
  const json j = json::parse(m.bundle.provenance, nullptr, false);
  if (j.is_object() && j.contains("low_pass") && j["low_pass"].is_number()) return j["low_pass"].get<float>();
  return splat::kLowPass;
}

// Each node's own Gaussians, for drawing the regularisers' samples.
std::vector<std::vector<int64_t>> membersOf(const GaussianCloud& c, int nodes) {
  std::vector<std::vector<int64_t>> m(static_cast<size_t>(nodes));
  for (size_t i = 0; i < c.size(); ++i) m[static_cast<size_t>(c.nodeIds[i])].push_back(static_cast<int64_t>(i));
  return m;
}

struct Sample {
  torch::Tensor rows, nodeOf;
};

// Up to `count` of each node's Gaussians, drawn with replacement.
Sample drawSample(const std::vector<std::vector<int64_t>>& members, int count, std::mt19937_64& rng) {
  std::vector<int64_t> rows, nodes;
  for (size_t n = 0; n < members.size(); ++n) {
    const std::vector<int64_t>& m = members[n];
    if (m.empty()) continue;
    std::uniform_int_distribution<size_t> pick(0, m.size() - 1);
    const size_t k = std::min(static_cast<size_t>(count), m.size());
    for (size_t j = 0; j < k; ++j) rows.push_back(m[pick(rng)]), nodes.push_back(static_cast<int64_t>(n));
  }
  return {torch::tensor(rows, torch::kInt64), torch::tensor(nodes, torch::kInt64)};
}

// The Gaussians as the server shows them at time t: every one moved by its node's transform
// (the rasterizer normalises the rotations).
GaussianTensors posed(const CanonicalGaussians& g, const networks::RigidBatch& m) {
  GaussianTensors t = deformed(g, DeformNet(nullptr), 0.0);
  t.means = m.apply(t.means);
  t.rotations = networks::quatMultiply(m.q, t.rotations);
  return t;
}

class Decomposition {
 public:
  Decomposition(const HierarchyOptions& o, networks::Model model, int firstIteration, const fs::path& folder)
      : o_(o), p_(o.profile), model_(std::move(model)), tree_(model_.bundle.tree), it_(firstIteration), log_(folder) {
    if (firstIteration > 0) log_.resumeAt(firstIteration);
    else log_.start();
    dataset::ReadOptions ro;
    ro.masks = false;
    train_ = dataset::readSplit(o.data, "train", ro);
    for (const dataset::View& v : train_.views) targets_.push_back(imageTensor(v.image));
    raster_.lowPass = bundleLowPass(model_);
    raster_.threads = o.threads;
    extent_ = cameraExtent(train_);
    g_ = CanonicalGaussians::fromCloud(model_.bundle.cloud);
    adam_.attach(&g_, {p_.lrPositionFinal * 10 * extent_, p_.lrScale, p_.lrRotation, p_.lrOpacity, p_.lrFeature,
                       p_.lrFeature / 20});
    stack_ = networks::NetworkStack(model_.networks->config(), model_.networks->size());
    stack_->load(*model_.networks);
    netAdam_ = std::make_unique<torch::optim::Adam>(stack_->parameters(), torch::optim::AdamOptions(p_.lrNode).eps(1e-15));
    nodeOf_ = torch::tensor(std::vector<int64_t>(model_.bundle.cloud.nodeIds.begin(), model_.bundle.cloud.nodeIds.end()),
                            torch::kInt64);
    members_ = membersOf(model_.bundle.cloud, tree_.size());
    alpha_ = paperAlpha(tree_, p_.alphaSpatial);
    rng_.seed(o.seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(firstIteration));
  }

  // Runs to the profile's last iteration or until shouldStop; returns the iteration reached.
  int run(DecomposeResult* r) {
    const int total = p_.decomposeIterations;
    const InputNormalization& norm = model_.networks->normalization();
    const double scale = norm.scale;
    std::optional<cli::ProgressBar> bar;
    if (o_.progress) bar.emplace("decompose", total, "it", it_);
    double psnrSum = 0, lossSum = 0;
    int window = 0;
    const auto start = std::chrono::steady_clock::now();
    while (it_ < total) {
      const int it = ++it_;
      schedule(it);
      const size_t k = rng_() % train_.views.size();
      const dataset::View& view = train_.views[k];
      const networks::RigidBatch m =
          networks::hierarchyMotion(stack_, norm, tree_, nodeOf_, g_.means, view.time, networks::MotionMode::PerNode);
      const torch::Tensor image = rasterize(posed(g_, m), view.camera, raster_);
      torch::Tensor loss = photometricLoss(image, targets_[k], p_.ssimWeight);
      const Sample s = drawSample(members_, p_.regPoints, rng_);
      const networks::LocalBatch local =
          networks::localMotion(stack_, norm, tree_, s.nodeOf, g_.means.detach().index_select(0, s.rows), view.time);
      const LocalPredictions lp{s.nodeOf, local.rotation, local.center, local.translation};
      // A term whose weight is 0 is not computed.
      if (p_.betaTemporal > 0) loss = loss + p_.betaTemporal * temporalConsistency(lp, tree_.size(), scale);
      if (p_.gammaOrthogonal > 0) loss = loss + p_.gammaOrthogonal * hierarchicalOrthogonality(lp, tree_);
      if (it % static_cast<int>(train_.views.size()) == 0) loss = loss + spatialConsistency(lp, alpha_, scale);
      if (p_.fidelity > 0) loss = loss + p_.fidelity * fidelityGap(m, s, g_.means.detach(), view.time, scale);
      adam_.zeroGrad();
      netAdam_->zero_grad();
      loss.backward();
      if (p_.decomposeGaussians) adam_.step();
      netAdam_->step();
      psnrSum += psnr(image.detach(), targets_[k]);
      lossSum += loss.item<double>();
      ++window;
      if (window == 50 || it == total) {
        r->trainPsnr = psnrSum / window;
        lastLoss_ = lossSum / window;
        log_.record(it, lastLoss_, r->trainPsnr, g_.size(),
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        psnrSum = lossSum = 0;
        window = 0;
      }
      if (bar) {
        char detail[96];
        std::snprintf(detail, sizeof detail, "loss %.4f  PSNR %.2f dB", lastLoss_, r->trainPsnr);
        bar->update(it, detail);
      }
      if (o_.shouldStop && o_.shouldStop(it)) break;
    }
    return it_;
  }

  TrainingLog& log() { return log_; }

  // Where the per-Gaussian composition moves the sample's Gaussians against where the per-node
  // motion `served` does (its rows for every Gaussian).
  torch::Tensor fidelityGap(const networks::RigidBatch& served, const Sample& s, const torch::Tensor& means, double tau,
                            double scale) {
    const torch::Tensor x = means.index_select(0, s.rows);
    const networks::RigidBatch own = networks::hierarchyMotion(stack_, model_.networks->normalization(), tree_, s.nodeOf,
                                                               x, tau, networks::MotionMode::PerGaussian);
    // The served side is the target: the gap moves the networks between anchor and Gaussians, not the anchors.
    const torch::Tensor qn = served.q.detach().index_select(0, s.rows), tn = served.t.detach().index_select(0, s.rows);
    const torch::Tensor d = own.apply(x) - (networks::quatRotate(qn, x) + tn);
    const torch::Tensor dot = (own.q * qn).sum(1);
    return (d.square().sum(1) / (scale * scale) + 1 - dot.square()).mean();
  }

  // The bundle as trained so far.
  networks::Model result() const {
    networks::Model m = model_;
    m.bundle.cloud = g_.toCloud();
    m.bundle.cloud.nodeIds = model_.bundle.cloud.nodeIds;
    m.networks = std::make_shared<NetworkBank>(stack_->toBank(model_.networks->normalization()));
    return m;
  }

 private:
  void schedule(int it) {
    const double t = static_cast<double>(it) / p_.decomposeIterations;
    adam_.setLr(0, logLerp(p_.lrPositionFinal * 10, p_.lrPositionFinal, t) * extent_);
    for (auto& group : netAdam_->param_groups())
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(logLerp(p_.lrNode, p_.lrNodeFinal, t));
  }

  HierarchyOptions o_;
  TrainProfile p_;
  networks::Model model_;
  MotionTree tree_;
  int it_;
  TrainingLog log_;
  dataset::Split train_;
  std::vector<torch::Tensor> targets_;
  RasterOptions raster_;
  double extent_ = 1;
  CanonicalGaussians g_;
  GaussianAdam adam_;
  networks::NetworkStack stack_{nullptr};
  std::unique_ptr<torch::optim::Adam> netAdam_;
  torch::Tensor nodeOf_;
  std::vector<std::vector<int64_t>> members_;
  std::vector<double> alpha_;
  std::mt19937_64 rng_;
  double lastLoss_ = 0;
};

json provenanceOf(const networks::Model& init, const HierarchyOptions& o, int iterations) {
  json j = json::parse(init.bundle.provenance, nullptr, false);
  if (!j.is_object()) j = json::object();
  j["stage"] = "decompose";
  j["decomposition"] = {{"iterations", iterations},
                        {"alpha", o.profile.alphaSpatial},
                        {"beta", o.profile.betaTemporal},
                        {"gamma", o.profile.gammaOrthogonal}};
  return j;
}

}  // namespace

DecomposeResult runDecomposeStage(const HierarchyOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path folder = fs::path(o.out) / "decompose", init = fs::path(o.out) / "init";
  DecomposeResult r;
  r.folder = folder.string();
  if (keepFinished(o, folder)) {
    r.kept = true;
    if (o.progress) std::fprintf(stderr, "decompose: %s is finished (--resume keeps it)\n", r.folder.c_str());
    return r;
  }
  if (!fs::exists(init / kStageManifest))
    throw FormatError(init.string(), "holds no finished init stage (run --stages init first)");
  retainFreedMemory();
  useThreads(o.threads);
  networks::Model startModel = networks::readModel(init.string());
  const networks::Model initModel = startModel;
  int first = 0;
  // An interrupted run left its bundle and iteration: --resume goes on from there.
  if (o.resume && fs::exists(folder / kProgress)) {
    std::ifstream in(folder / kProgress);
    const json j = json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.contains("iteration") || !j["iteration"].is_number_integer())
      throw FormatError((folder / kProgress).string(), "has no integer \"iteration\"");
    startModel = networks::readModel(folder.string());
    first = std::min(j["iteration"].get<int>(), o.profile.decomposeIterations);
    if (o.progress) std::fprintf(stderr, "decompose: resuming at iteration %d\n", first);
  }
  if (o.progress)
    std::fprintf(stderr, "decompose: %d nodes, %zu Gaussians, %d iterations\n", startModel.bundle.tree.size(),
                 startModel.bundle.cloud.size(), o.profile.decomposeIterations);
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw FormatError(folder.string(), "cannot create folder: " + ec.message());
  Decomposition d(o, std::move(startModel), first, folder);
  r.iterations = d.run(&r);
  r.interrupted = r.iterations < o.profile.decomposeIterations;

  networks::Model model = d.result();
  model.bundle.provenance = provenanceOf(initModel, o, r.iterations).dump();
  if (!r.interrupted) {  // the served motion on unseen views
    const std::string split = fs::exists(fs::path(o.data) / "transforms_val.json") ? "val" : "train";
    dataset::ReadOptions ro;
    ro.masks = false;
    BundleRenderOptions bo;
    bo.lowPass = bundleLowPass(model);
    const SplitScore score = evaluateBundle(BundlePoser(model, networks::MotionMode::PerNode),
                                            dataset::readSplit(o.data, split, ro), bo);
    r.scoredOn = split;
    r.psnr = score.psnr;
    r.ssim = score.ssim;
    d.log().recordVal(r.iterations, score.psnr, score.ssim);
    d.log().plot("decomposition: training loss and PSNR (per-node motion)");
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::string problem = model.bundle.validate();
  if (!problem.empty()) throw std::runtime_error("decompose: the hierarchy is not a valid bundle: " + problem);
  openStageFolder(folder);
  networks::writeModel(folder.string(), model);
  StagedFiles files(folder);
  if (r.interrupted) {
    writeText(files, kProgress, json{{"iteration", r.iterations}}.dump() + "\n");
    files.commit();
    return r;
  }
  writeText(files, "hierarchy_decompose.dot", toDot(model.bundle.tree, model.bundle.sceneName + ": decomposed hierarchy"));
  const json report = {{"stage", "decompose"},
                       {"iterations", r.iterations},
                       {"train_psnr", r.trainPsnr},
                       {"scored_on", r.scoredOn},
                       {"psnr", r.psnr},
                       {"ssim", r.ssim},
                       {"gaussians", model.bundle.cloud.size()},
                       {"nodes", model.bundle.tree.size()},
                       {"seconds", r.seconds}};
  writeText(files, "decompose.json", report.dump(2) + "\n");
  writeText(files, kStageManifest, json{{"stage", "decompose"}, {"complete", true}}.dump(2) + "\n");
  files.commit();
  fs::remove(folder / kProgress, ec);
  return r;
}

}  // namespace mhg::train
