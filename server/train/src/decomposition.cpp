#include "decomposition.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "mhg/cli/logger.h"
#include "mhg/cli/progress_bar.h"
#include "mhg/networks/flatten.h"
#include "mhg/train/bundle_evaluation.h"
#include "mhg/train/deform_trainer.h"
#include "mhg/train/hierarchy_losses.h"
#include "mhg/train/image_tensor.h"
#include "mhg/train/losses.h"
#include "mhg/train/mask_reassignment.h"
#include "mhg/train/mask_term.h"

namespace mhg::train {
using nlohmann::json;

float bundleLowPass(const networks::Model& m) {
  const json j = json::parse(m.bundle.provenance, nullptr, false);
  if (j.is_object() && j.contains("low_pass") && j["low_pass"].is_number()) return j["low_pass"].get<float>();
  return splat::kLowPass;
}

SplitScore scoreServed(const networks::Model& model, const std::string& data, std::string* split) {
  *split = std::filesystem::exists(std::filesystem::path(data) / "transforms_val.json") ? "val" : "train";
  dataset::ReadOptions ro;
  ro.masks = false;
  BundleRenderOptions bo;
  bo.lowPass = bundleLowPass(model);
  return evaluateBundle(BundlePoser(model, networks::MotionMode::PerNode), dataset::readSplit(data, *split, ro), bo);
}

TrainingImages TrainingImages::read(const std::string& data, bool masks) {
  TrainingImages t;
  dataset::ReadOptions ro;
  ro.masks = masks;
  t.split = dataset::readSplit(data, "train", ro);
  for (dataset::View& v : t.split.views)
    if (v.masks.size() > 1) v.masks.erase(v.masks.begin(), v.masks.end() - 1);
  for (const dataset::View& v : t.split.views) t.targets.push_back(imageTensor(v.image));
  t.extent = cameraExtent(t.split);
  return t;
}

namespace {

class ServedMotion : public DeformationSource {
 public:
  explicit ServedMotion(const networks::Model& m)
      : poser_(m, networks::MotionMode::PerNode), lowPass_(bundleLowPass(m)) {}
  const GaussianCloud& canonical() const override { return poser_.model().bundle.cloud; }
  DeformedState at(double t) const override {
    const GaussianCloud c = poser_.at(t);
    DeformedState s;
    for (size_t i = 0; i < c.size(); ++i) {
      s.positions.push_back(c.position(i));
      const float* q = &c.rotations[4 * i];
      s.rotations.push_back(Quatf(q[0], q[1], q[2], q[3]).normalized());
    }
    return s;
  }
  std::string description() const override { return "the served motion"; }
  float lowPass() const override { return lowPass_; }

 private:
  BundlePoser poser_;
  float lowPass_;
};

}  // namespace

std::unique_ptr<DeformationSource> servedMotion(const networks::Model& model) {
  return std::make_unique<ServedMotion>(model);
}

std::vector<int> maskIdsOfNodes(const networks::Model& model, const dataset::Split& masks) {
  MaskReassignOptions mo;
  mo.level = masks.maskLevels();
  mo.share = 1;  // nothing moves
  mo.lowPass = bundleLowPass(model);
  return reassignByMasks(*servedMotion(model), model.bundle.tree.size(), masks, mo).maskIdOfNode;
}

json flattenServed(networks::Model& model, const HierarchyOptions& o) {
  const TrainProfile& p = o.profile;
  if (p.flattenSteps <= 0) return nullptr;
  const GaussianCloud& c = model.bundle.cloud;
  std::vector<std::vector<size_t>> members(static_cast<size_t>(model.bundle.tree.size()));
  for (size_t i = 0; i < c.size(); ++i) members[static_cast<size_t>(c.nodeIds[i])].push_back(i);
  std::mt19937_64 rng(o.seed);
  std::vector<Vec3> points;
  std::vector<int> nodeOf;
  for (std::vector<size_t>& m : members) {
    std::shuffle(m.begin(), m.end(), rng);
    for (size_t k = 0; k < std::min(static_cast<size_t>(p.flattenPoints), m.size()); ++k) {
      points.push_back(c.position(m[k]).cast<double>());
      nodeOf.push_back(c.nodeIds[m[k]]);
    }
  }
  networks::FlattenOptions fo;
  fo.steps = p.flattenSteps;
  fo.extent = model.bundle.ranges.position;
  const Logger log = o.progress
                         ? Logger([](const std::string& line) { std::fprintf(stderr, "flatten: %s\n", line.c_str()); })
                         : Logger();
  networks::FlattenReport r;
  model.networks = std::make_shared<NetworkBank>(
      networks::flattenNetworks(model.bundle.tree, *model.networks, fo, log, &r, points, nodeOf));
  if (o.progress)
    std::fprintf(stderr,
                 "flatten: per-Gaussian against served motion %.5f -> %.5f S (%.3f -> %.3f deg); served moved %.5f S, "
                 "%.1f s\n",
                 r.gapBefore, r.gapAfter, r.gapRotationBeforeDeg, r.gapRotationAfterDeg, r.servedShift, r.seconds);
  return {{"steps", r.steps},
          {"points", points.size()},
          {"times", fo.times},
          {"gap_before", r.gapBefore},
          {"gap_after", r.gapAfter},
          {"gap_rotation_before_deg", r.gapRotationBeforeDeg},
          {"gap_rotation_after_deg", r.gapRotationAfterDeg},
          {"served_shift", r.servedShift},
          {"seconds", r.seconds}};
}

namespace {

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

}  // namespace

Decomposition::Decomposition(const HierarchyOptions& o, networks::Model model, const TrainingImages& images,
                             TrainingLog& log, int first, int total, int logOffset)
    : o_(o),
      p_(o.profile),
      model_(std::move(model)),
      tree_(model_.bundle.tree),
      images_(images),
      log_(log),
      it_(first),
      total_(total),
      logOffset_(logOffset) {
  raster_.lowPass = bundleLowPass(model_);
  raster_.threads = o.threads;
  g_ = CanonicalGaussians::fromCloud(model_.bundle.cloud);
  adam_.attach(&g_, {p_.lrPositionFinal * 10 * images.extent, p_.lrScale, p_.lrRotation, p_.lrOpacity, p_.lrFeature,
                     p_.lrFeature / 20});
  stack_ = networks::NetworkStack(model_.networks->config(), model_.networks->size());
  stack_->load(*model_.networks);
  netAdam_ =
      std::make_unique<torch::optim::Adam>(stack_->parameters(), torch::optim::AdamOptions(p_.lrNode).eps(1e-15));
  nodeOf_ = torch::tensor(std::vector<int64_t>(model_.bundle.cloud.nodeIds.begin(), model_.bundle.cloud.nodeIds.end()),
                          torch::kInt64);
  members_ = membersOf(model_.bundle.cloud, tree_.size());
  alpha_ = paperAlpha(tree_, p_.alphaSpatial);
  rng_.seed(o.seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(first + logOffset));
}

int Decomposition::run(const char* label, double* trainPsnr) {
  const InputNormalization& norm = model_.networks->normalization();
  const double scale = norm.scale;
  const std::vector<dataset::View>& views = images_.split.views;
  std::optional<cli::ProgressBar> bar;
  if (o_.progress) bar.emplace(label, total_, "it", it_);
  double psnrSum = 0, lossSum = 0;
  int window = 0;
  const auto start = std::chrono::steady_clock::now();
  while (it_ < total_) {
    const int it = ++it_;
    schedule(it);
    const size_t k = rng_() % views.size();
    const dataset::View& view = views[k];
    const networks::RigidBatch m =
        networks::hierarchyMotion(stack_, norm, tree_, nodeOf_, g_.means, view.time, networks::MotionMode::PerNode);
    const torch::Tensor image = rasterize(posed(g_, m), view.camera, raster_);
    torch::Tensor loss = photometricLoss(image, images_.targets[k], p_.ssimWeight);
    const Sample s = drawSample(members_, p_.regPoints, rng_);
    const networks::LocalBatch local =
        networks::localMotion(stack_, norm, tree_, s.nodeOf, g_.means.detach().index_select(0, s.rows), view.time);
    const LocalPredictions lp{s.nodeOf, local.rotation, local.center, local.translation};
    // A term whose weight is 0 is not computed.
    if (p_.betaTemporal > 0) loss = loss + p_.betaTemporal * temporalConsistency(lp, tree_.size(), scale);
    if (p_.gammaOrthogonal > 0) loss = loss + p_.gammaOrthogonal * hierarchicalOrthogonality(lp, tree_);
    if (it % static_cast<int>(views.size()) == 0) loss = loss + spatialConsistency(lp, alpha_, scale);
    if (p_.fidelity > 0)
      loss = loss + p_.fidelity * fidelityGap(m, s.rows, s.nodeOf, g_.means.detach(), view.time, scale);
    if (p_.maskWeight > 0 && !maskNodes_.empty()) loss = loss + p_.maskWeight * maskTerm(m, k);
    adam_.zeroGrad();
    netAdam_->zero_grad();
    loss.backward();
    if (p_.decomposeGaussians) adam_.step();
    netAdam_->step();
    psnrSum += psnr(image.detach(), images_.targets[k]);
    lossSum += loss.item<double>();
    ++window;
    if (window == 50 || it == total_) {
      *trainPsnr = psnrSum / window;
      lastLoss_ = lossSum / window;
      log_.record(logOffset_ + it, lastLoss_, *trainPsnr, g_.size(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      psnrSum = lossSum = 0;
      window = 0;
    }
    if (bar) {
      char detail[96];
      std::snprintf(detail, sizeof detail, "loss %.4f  PSNR %.2f dB", lastLoss_, *trainPsnr);
      bar->update(it, detail);
    }
    if (o_.shouldStop && o_.shouldStop(logOffset_ + it)) break;
  }
  return it_;
}

// Where the per-Gaussian composition moves the sample's Gaussians against where the per-node
// motion `served` does (its rows for every Gaussian).
torch::Tensor Decomposition::fidelityGap(const networks::RigidBatch& served, const torch::Tensor& rows,
                                         const torch::Tensor& nodeOf, const torch::Tensor& means, double tau,
                                         double scale) {
  const torch::Tensor x = means.index_select(0, rows);
  const networks::RigidBatch own = networks::hierarchyMotion(stack_, model_.networks->normalization(), tree_, nodeOf, x,
                                                             tau, networks::MotionMode::PerGaussian);
  // The served side is the target: the gap moves the networks between anchor and Gaussians, not the anchors.
  const torch::Tensor qn = served.q.detach().index_select(0, rows), tn = served.t.detach().index_select(0, rows);
  const torch::Tensor d = own.apply(x) - (networks::quatRotate(qn, x) + tn);
  const torch::Tensor dot = (own.q * qn).sum(1);
  return (d.square().sum(1) / (scale * scale) + 1 - dot.square()).mean();
}

void Decomposition::useMasks(const std::vector<int>& maskIdOfNode) {
  maskNodes_.clear();
  if (images_.split.maskLevels() < 1 || maskIdOfNode.empty()) return;
  for (const dataset::View& v : images_.split.views)
    maskNodes_.push_back(maskNodeMap(v.masks.back(), v.camera.width, v.camera.height, maskIdOfNode));
}

// Three nodes a step, drawn at random (mask_term.h).
torch::Tensor Decomposition::maskTerm(const networks::RigidBatch& served, size_t view) {
  const int nodes = tree_.size();
  std::vector<int64_t> group;
  while (static_cast<int>(group.size()) < std::min(3, nodes)) {
    const int64_t k = static_cast<int64_t>(rng_() % static_cast<uint64_t>(nodes));
    if (std::find(group.begin(), group.end(), k) == group.end()) group.push_back(k);
  }
  return train::maskTerm(posed(g_, served), nodeOf_, maskNodes_[view], group, images_.split.views[view].camera,
                         raster_);
}

networks::Model Decomposition::result() const {
  networks::Model m = model_;
  m.bundle.cloud = g_.toCloud();
  m.bundle.cloud.nodeIds = model_.bundle.cloud.nodeIds;
  m.networks = std::make_shared<NetworkBank>(stack_->toBank(model_.networks->normalization()));
  return m;
}

void Decomposition::schedule(int it) {
  const double t = static_cast<double>(it) / total_;
  adam_.setLr(0, logLerp(p_.lrPositionFinal * 10, p_.lrPositionFinal, t) * images_.extent);
  for (auto& group : netAdam_->param_groups())
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(logLerp(p_.lrNode, p_.lrNodeFinal, t));
}

}  // namespace mhg::train
