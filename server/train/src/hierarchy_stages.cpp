#include "mhg/train/hierarchy_stages.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "mhg/dataset/dnerf.h"
#include "mhg/hierarchy/dot.h"
#include "mhg/networks/model.h"
#include "mhg/scene/format_error.h"
#include "mhg/train/hierarchy_init.h"
#include "mhg/train/mask_parts.h"
#include "mhg/train/memory.h"
#include "stage_folder.h"

namespace mhg::train {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

ModelBundle bundleFrame(const HierarchyOptions& o, const DeformationSource& source) {
  ModelBundle b;
  if (o.groundTruth) {  // the synthetic scene's own name, duration and box
    const ModelBundle gt = readBundle((fs::path(o.data) / "gt").string());
    b.sceneName = gt.sceneName;
    b.duration = gt.duration;
    b.boundsMin = gt.boundsMin;
    b.boundsMax = gt.boundsMax;
  } else {
    b.sceneName = fs::path(o.data).lexically_normal().filename().string();
    if (b.sceneName.empty()) b.sceneName = fs::path(o.data).lexically_normal().parent_path().filename().string();
    source.canonical().bounds(&b.boundsMin, &b.boundsMax);
  }
  b.normalization = InputNormalization::forBox(b.boundsMin, b.boundsMax);
  return b;
}

// Up to `count` Gaussians of each node's subtree, drawn without replacement: per-Gaussian
// composition evaluates a node's network at every Gaussian below it.
std::vector<std::vector<Vec3>> distillationPoints(const GaussianCloud& c, const MotionTree& tree, size_t count,
                                                  uint64_t seed) {
  const int nodes = tree.size();
  std::vector<std::vector<size_t>> members(static_cast<size_t>(nodes));
  for (size_t i = 0; i < c.size(); ++i)
    for (int n = c.nodeIds[i]; n >= 0; n = tree.node(n).parent) members[static_cast<size_t>(n)].push_back(i);
  std::mt19937_64 rng(seed);
  std::vector<std::vector<Vec3>> out(static_cast<size_t>(nodes));
  for (int n = 0; n < nodes; ++n) {
    std::vector<size_t>& m = members[static_cast<size_t>(n)];
    std::shuffle(m.begin(), m.end(), rng);
    for (size_t k = 0; k < std::min(count, m.size()); ++k) out[static_cast<size_t>(n)].push_back(c.position(m[k]).cast<double>());
  }
  return out;
}

json nodeReport(const InitialHierarchy& h) {
  json nodes = json::array();
  for (const MotionNode& n : h.tree.nodes()) {
    const size_t part = static_cast<size_t>(std::find(h.nodeOfPart.begin(), h.nodeOfPart.end(), n.id) - h.nodeOfPart.begin());
    nodes.push_back({{"id", n.id},
                     {"parent", n.parent},
                     {"edge", edgeTypeName(n.edge)},
                     {"gaussians", n.gaussians},
                     {"rigidity_residual", h.motions.residual[static_cast<size_t>(n.id)]},
                     {"joint_cost", h.partTree.cost[part]},
                     {"center", {n.canonicalCenter.x(), n.canonicalCenter.y(), n.canonicalCenter.z()}}});
  }
  return nodes;
}

}  // namespace

InitResult runInitStage(const HierarchyOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path folder = fs::path(o.out) / "init";
  InitResult r;
  r.folder = folder.string();
  if (keepFinished(o, folder)) {
    const ModelBundle b = readBundle(folder.string());
    r.kept = true;
    r.nodes = b.tree.size();
    r.layers = b.tree.layerCount();
    if (o.progress) std::fprintf(stderr, "init: %s is finished (--resume keeps it)\n", r.folder.c_str());
    return r;
  }
  const TrainProfile& p = o.profile;
  // Distillation frees and allocates the same buffers every step: without this, once the
  // mask renders have grown the heap, glibc trims it each step (44 s of page faults against 8).
  retainFreedMemory();
  useThreads(o.threads);
  const std::unique_ptr<DeformationSource> source =
      o.groundTruth ? openGroundTruthSource(o.data) : openLearnedSource(o.out);
  if (source->canonical().size() < 3) throw FormatError(source->description(), "has fewer than 3 Gaussians");
  HierarchyInitOptions io;
  io.parts.times = r.times = hierarchyTimes(o);
  io.parts.clustering.minClusterSize = static_cast<size_t>(p.minClusterSize);
  io.parts.neighbours = p.motionNeighbours;
  io.parts.clustering.allowSingleCluster = p.motionSplitWhole == 0;
  io.parts.clustering.seed = static_cast<unsigned>(o.seed);
  io.tree.freeCost = p.ucCost;
  io.tree.carried = p.ucCarried;
  io.nonRigidResidual = p.ncResidual;
  io.driftCost = p.ncCost;
  io.stillRotation = p.removeRotation * 2 * 3.141592653589793;
  io.stillJoint = p.removeJoint;
  if (o.progress)
    std::fprintf(stderr, "init: %zu Gaussians from %s, %d times\n", source->canonical().size(),
                 source->description().c_str(), r.times);
  // Parts from the dataset's masks where it has them (and use_masks is on), else from motion.
  std::string partsFrom = "motion";
  InitialHierarchy h;
  if (usesMasks(o)) {
    dataset::ReadOptions ro;
    const dataset::Split train = dataset::readSplit(o.data, "train", ro);
    const MaskParts mp = partsFromMasks(*source, train, train.maskLevels(), source->lowPass());
    RigidParts given;
    given.labels = mp.labels;
    given.parts = mp.parts;
    given.translationRange = translationRange(*source, r.times);
    partsFrom = "masks (level " + std::to_string(train.maskLevels()) + ", " + std::to_string(mp.parts) + " ids, " +
                std::to_string(static_cast<int>(100 * mp.shown)) + "% of the Gaussians shown)";
    // Joining still parts undoes what motion clustering over-cuts; a mask part is the images'
    // word that it is a part, however little it moves against its neighbour in the clip (the
    // learned arm's first link, 0.09 rad RMS against the base: mIoU 0.683 kept, 0.53 joined).
    io.stillRotation = 0;
    h = initHierarchy(*source, io, given);
  } else {
    h = initHierarchy(*source, io);
  }
  if (o.progress) std::fprintf(stderr, "init: parts from %s\n", partsFrom.c_str());
  r.nodes = h.tree.size();
  r.layers = h.tree.layerCount();
  r.explained = h.explained;
  if (o.progress) std::fprintf(stderr, "init: %d nodes in %d layers; distilling the node networks\n", r.nodes, r.layers);

  networks::Model model;
  model.bundle = bundleFrame(o, *source);
  model.bundle.ranges = h.ranges;
  model.bundle.tree = h.tree;
  model.bundle.cloud = source->canonical();
  model.bundle.cloud.nodeIds = h.nodeOf;
  model.bundle.networkConfig = p.nodeNetwork;
  networks::FitOptions fo;
  fo.network = p.nodeNetwork;
  fo.normalization = model.bundle.normalization;
  fo.steps = p.distillSteps;
  fo.times = r.times;
  fo.seed = static_cast<unsigned>(o.seed);
  fo.extent = h.ranges.position;
  fo.samples = distillationPoints(model.bundle.cloud, h.tree, static_cast<size_t>(p.distillPoints), o.seed);
  const Logger log = o.progress ? Logger([](const std::string& line) { std::fprintf(stderr, "init: %s\n", line.c_str()); })
                                : Logger();
  model.networks = std::make_shared<NetworkBank>(networks::fitNetworks(h.tree, partLocalMotion(h), fo, log, &r.fit));
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const json fit = {{"steps", r.fit.steps},
                    {"max_rotation_error_deg", r.fit.maxRotationErrorDeg},
                    {"mean_rotation_error_deg", r.fit.meanRotationErrorDeg},
                    {"max_position_error", r.fit.maxPositionError},
                    {"mean_position_error", r.fit.meanPositionError}};
  model.bundle.provenance =
      json{{"tool", "mhg-train"},
           {"stage", "init"},
           {"source", source->description()},
           {"data", fs::absolute(o.data).lexically_normal().string()},
           {"low_pass", source->lowPass()},
           {"distillation", fit}}
          .dump();
  const std::string problem = model.bundle.validate();
  if (!problem.empty()) throw std::runtime_error("init: the hierarchy is not a valid bundle: " + problem);

  openStageFolder(folder);
  networks::writeModel(folder.string(), model);
  StagedFiles files(folder);
  writeText(files, "hierarchy_init.dot", toDot(h.tree, model.bundle.sceneName + ": initial hierarchy"));
  const MovingSubtree moving = movingSubtree(*source, h.tree, h.nodeOf, h.ranges.position, r.times);
  const json report = {{"stage", "init"},
                       {"moving", {{"threshold", moving.threshold},
                                   {"moving", moving.moving},
                                   {"still", moving.still},
                                   {"node", moving.node},
                                   {"moving_share", moving.movingShare},
                                   {"still_share", moving.stillShare}}},
                       {"source", source->description()},
                       {"gaussians", model.bundle.cloud.size()},
                       {"times", r.times},
                       {"explained_variance", h.explained},
                       {"parts_from", partsFrom},
                       {"ranges", {{"rotation", h.ranges.rotation}, {"position", h.ranges.position}, {"translation", h.ranges.translation}}},
                       {"layers", r.layers},
                       {"merges", h.merges},
                       {"nodes", nodeReport(h)},
                       {"distillation", fit},
                       {"seconds", r.seconds}};
  writeText(files, "init.json", report.dump(2) + "\n");
  writeText(files, kStageManifest, json{{"stage", "init"}, {"source", source->description()}, {"complete", true}}.dump(2) + "\n");
  files.commit();
  return r;
}

std::string publishBundle(const std::string& out, const std::string& stage) {
  const fs::path from = fs::path(out) / stage, to = fs::path(out) / "bundle";
  const networks::Model m = networks::readModel(from.string());
  networks::writeModel(to.string(), m);
  return to.string();
}

}  // namespace mhg::train
