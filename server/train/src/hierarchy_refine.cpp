// The refine stage (paper Sec. 3.4): rounds of refinement (refinement.h) on OUT/decompose, each
// followed by decomposition (decomposition.h) of the changed hierarchy. New nodes start from
// the network of the node they came from (a constrained child split off with its head zeroed:
// at rest against its parent); a merged node keeps the larger one's.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "decomposition.h"
#include "mhg/hierarchy/dot.h"
#include "mhg/networks/model.h"
#include "mhg/scene/format_error.h"
#include "mhg/train/hierarchy_init.h"
#include "mhg/train/hierarchy_stages.h"
#include "mhg/train/mask_reassignment.h"
#include "mhg/train/memory.h"
#include "mhg/train/refinement.h"
#include "stage_folder.h"
#include "training_log.h"

namespace mhg::train {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kOperations = "operations.jsonl";

RefineOptions refineOptions(const TrainProfile& p) {
  RefineOptions r;
  r.merge = p.refineMerge;
  r.remove = p.refineRemove;
  r.split = p.refineSplit;
  r.reassign = p.refineReassign;
  r.outliers = p.refineOutliers;
  r.floor = p.refineFloor;
  r.passes = p.refinePasses;
  r.edges.tree.freeCost = p.ucCost;
  r.edges.nonRigidResidual = p.ncResidual;
  r.edges.driftCost = p.ncCost;
  return r;
}

// The model over the refined hierarchy: its tree, each Gaussian's node, each node's network.
networks::Model restructured(const networks::Model& m, const RefinedHierarchy& r) {
  networks::Model out = m;
  out.bundle.tree = r.tree;
  out.bundle.cloud.nodeIds = r.nodeOf;
  std::vector<NodeNetwork> nets;
  for (size_t k = 0; k < r.networkFrom.size(); ++k) {
    nets.push_back(m.networks->networks()[static_cast<size_t>(r.networkFrom[k])]);
    if (r.atRest[k]) {  // the head predicts no local motion (rotation vector 0, T 0, dP 0) about the joint
      DenseLayer& head = nets.back().layers.back();
      std::fill(head.weight.begin(), head.weight.end(), 0.0f);
      std::fill(head.bias.begin(), head.bias.end(), 0.0f);
      const InputNormalization& norm = m.networks->normalization();
      const Vec3 c = (r.tree.node(static_cast<int>(k)).canonicalCenter - norm.center) / norm.scale;
      for (int j = 0; j < 3; ++j) head.bias[static_cast<size_t>(3 + j)] = static_cast<float>(c[j]);
    }
  }
  out.networks = std::make_shared<NetworkBank>(m.networks->config(), m.networks->normalization(), std::move(nets));
  return out;
}

json operationLine(int round, const RefineOperation& op) {
  return {{"round", round},
          {"op", op.kind},
          {"node", op.node},
          {"other", op.other},
          {"gaussians", op.gaussians},
          {"value", op.value},
          {"threshold", op.threshold},
          {"detail", op.detail}};
}

json provenanceOf(const networks::Model& m, const HierarchyOptions& o, int rounds, int iterations) {
  json j = json::parse(m.bundle.provenance, nullptr, false);
  if (!j.is_object()) j = json::object();
  j["stage"] = "refine";
  const TrainProfile& p = o.profile;
  j["refinement"] = {{"rounds", rounds},
                     {"iterations", iterations},
                     {"merge", p.refineMerge},
                     {"remove", p.refineRemove},
                     {"split", p.refineSplit},
                     {"reassign", p.refineReassign},
                     {"outliers", p.refineOutliers},
                     {"floor", p.refineFloor}};
  return j;
}

// Moves Gaussians to the node whose part the masks say they show under the served motion
// (mask_reassignment.h), in `model`; one operation per (from, to) pair.
// `moved`: the Gaussians moved so far, each moved at most once (mask_reassignment.h).
// `maskIdOfNode`: each node's mask part, as the votes before the moves gave it.
std::vector<RefineOperation> applyMaskReassignment(networks::Model& model, const dataset::Split& masks, double share,
                                                   std::vector<bool>& moved, std::vector<int>* maskIdOfNode) {
  MaskReassignOptions mo;
  mo.level = masks.maskLevels();
  mo.share = share;
  mo.lowPass = bundleLowPass(model);
  moved.resize(model.bundle.cloud.size(), false);
  const MaskReassignment m = reassignByMasks(*servedMotion(model), model.bundle.tree.size(), masks, mo, moved);
  *maskIdOfNode = m.maskIdOfNode;
  std::vector<RefineOperation> ops;
  if (m.moved == 0) return ops;
  for (size_t i = 0; i < m.nodeOf.size(); ++i)
    if (m.nodeOf[i] != model.bundle.cloud.nodeIds[i]) moved[i] = true;
  model.bundle.cloud.nodeIds = m.nodeOf;
  std::vector<MotionNode> nodes = model.bundle.tree.nodes();
  for (MotionNode& n : nodes) n.gaussians = 0;
  for (int32_t k : m.nodeOf) ++nodes[static_cast<size_t>(k)].gaussians;
  model.bundle.tree = MotionTree(std::move(nodes));
  for (const MaskMove& mv : m.moves) {
    RefineOperation op;
    op.kind = "mask_reassign";
    op.node = mv.from;
    op.other = mv.to;
    op.gaussians = mv.gaussians;
    op.value = mv.share;
    op.threshold = share;
    op.detail = "mask part " + std::to_string(m.maskIdOfNode[static_cast<size_t>(mv.from)]) + " -> " +
                std::to_string(m.maskIdOfNode[static_cast<size_t>(mv.to)]);
    ops.push_back(op);
  }
  return ops;
}

// The Gaussians the masks moved before an interruption (progress.json's "mask_moved", optional).
std::vector<bool> readMaskMoved(const fs::path& file, size_t gaussians) {
  std::ifstream in(file);
  const json j = json::parse(in, nullptr, false);
  std::vector<bool> moved(gaussians, false);
  if (!j.is_object() || !j.contains("mask_moved")) return moved;
  if (!j["mask_moved"].is_array()) throw FormatError(file.string(), "has a \"mask_moved\" that is not an array");
  for (const json& i : j["mask_moved"]) {
    if (!i.is_number_unsigned() || i.get<uint64_t>() >= gaussians)
      throw FormatError(file.string(),
                        "has a \"mask_moved\" entry that is no Gaussian index below " + std::to_string(gaussians));
    moved[i.get<size_t>()] = true;
  }
  return moved;
}

}  // namespace

RefineResult runRefineStage(const HierarchyOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path folder = fs::path(o.out) / "refine", from = fs::path(o.out) / "decompose";
  RefineResult r;
  r.folder = folder.string();
  if (keepFinished(o, folder)) {
    r.kept = true;
    if (o.progress) std::fprintf(stderr, "refine: %s is finished (--resume keeps it)\n", r.folder.c_str());
    return r;
  }
  if (!fs::exists(from / kStageManifest))
    throw FormatError(from.string(), "holds no finished decompose stage (run --stages decompose first)");
  const TrainProfile& p = o.profile;
  retainFreedMemory();
  useThreads(o.threads);
  networks::Model model = networks::readModel(from.string());
  r.nodesBefore = model.bundle.tree.size();
  const std::unique_ptr<DeformationSource> source =
      o.groundTruth ? openGroundTruthSource(o.data) : openLearnedSource(o.out);
  if (source->canonical().size() != model.bundle.cloud.size())
    throw FormatError(from.string(), "holds " + std::to_string(model.bundle.cloud.size()) + " Gaussians, " +
                                         source->description() + " " + std::to_string(source->canonical().size()));

  // An interrupted run left its bundle, its operations and where it stopped.
  int firstRound = 1, firstIteration = 0;
  std::string operations;
  std::vector<bool> maskMoved;
  if (o.resume && fs::exists(folder / kProgress)) {
    firstRound = readProgress(folder, "round");
    firstIteration = readProgress(folder, "iteration");
    if (firstRound < 1) throw FormatError((folder / kProgress).string(), "has a round below 1");
    model = networks::readModel(folder.string());
    maskMoved = readMaskMoved(folder / kProgress, model.bundle.cloud.size());
    std::ifstream in(folder / kOperations);
    std::stringstream ss;
    ss << in.rdbuf();
    operations = ss.str();
    if (o.progress) std::fprintf(stderr, "refine: resuming round %d at iteration %d\n", firstRound, firstIteration);
  }
  const int times = hierarchyTimes(o);
  if (o.progress)
    std::fprintf(stderr, "refine: %d nodes, %zu Gaussians; %d rounds of %d iterations; motion from %s at %d times\n",
                 model.bundle.tree.size(), model.bundle.cloud.size(), p.refineRounds, p.refineIterations,
                 source->description().c_str(), times);
  const Trajectories motion = Trajectories::sample(*source, times, model.bundle.ranges.translation);
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw FormatError(folder.string(), "cannot create folder: " + ec.message());
  TrainingLog log(folder);
  const int resumedAt = (firstRound - 1) * p.refineIterations + firstIteration;
  if (resumedAt > 0)
    log.resumeAt(resumedAt);
  else
    log.start();
  const bool masks = usesMasks(o);
  const TrainingImages images = TrainingImages::read(o.data, masks);
  const RefineOptions ro = refineOptions(p);

  for (int round = firstRound; round <= p.refineRounds; ++round) {
    const bool resumed = round == firstRound && firstIteration > 0;
    if (!resumed) {
      RefineOptions roRound = ro;
      const std::vector<RefineOperation> byMasks =
          masks && p.refineMaskShare < 1
              ? applyMaskReassignment(model, images.split, p.refineMaskShare, maskMoved, &roRound.maskPart)
              : std::vector<RefineOperation>{};
      for (const RefineOperation& op : byMasks) operations += operationLine(round, op).dump() + "\n";
      const RefinedHierarchy refined = refineHierarchy(motion, model.bundle.tree, model.bundle.cloud.nodeIds, roRound);
      for (const RefineOperation& op : refined.operations) operations += operationLine(round, op).dump() + "\n";
      if (o.progress)
        std::fprintf(stderr, "refine: round %d: %zu operations, %d nodes (noise level %.4f T)\n", round,
                     byMasks.size() + refined.operations.size(), refined.tree.size(), refined.floor);
      if (refined.operations.empty() && byMasks.empty()) {
        r.converged = true;
        r.rounds = round;
        break;
      }
      model = restructured(model, refined);
    }
    const int offset = (round - 1) * p.refineIterations;
    const std::vector<int> maskIds =
        masks && p.maskWeight > 0 ? maskIdsOfNodes(model, images.split) : std::vector<int>{};
    Decomposition d(o, std::move(model), images, log, resumed ? firstIteration : 0, p.refineIterations, offset);
    d.useMasks(maskIds);
    const std::string label = "refine " + std::to_string(round) + "/" + std::to_string(p.refineRounds);
    const int reached = d.run(label.c_str(), &r.trainPsnr);
    model = d.result();
    r.iterations = offset + reached;
    if (reached < p.refineIterations) {  // Ctrl-C: the bundle, the operations and where it stopped
      r.interrupted = true;
      openStageFolder(folder);
      networks::writeModel(folder.string(), model);
      StagedFiles files(folder);
      writeText(files, kOperations, operations);
      json moved = json::array();
      for (size_t i = 0; i < maskMoved.size(); ++i)
        if (maskMoved[i]) moved.push_back(i);
      writeText(files, kProgress, json{{"round", round}, {"iteration", reached}, {"mask_moved", moved}}.dump() + "\n");
      files.commit();
      return r;
    }
  }

  // Per round, how many of each operation (from the lines, which a resumed run read back).
  json rounds = json::object();
  std::istringstream lines(operations);
  for (std::string line; std::getline(lines, line);) {
    const json j = json::parse(line, nullptr, false);
    if (!j.is_object() || !j.contains("round") || !j.contains("op")) continue;
    json& counts = rounds[std::to_string(j["round"].get<int>())];
    const std::string op = j["op"].get<std::string>();
    counts[op] = (counts.is_object() && counts.contains(op) ? counts[op].get<int>() : 0) + 1;
    r.rounds = std::max(r.rounds, j["round"].get<int>());
    ++r.operations;
  }
  model.bundle.provenance = provenanceOf(model, o, r.rounds, r.iterations).dump();
  const json flattening = flattenServed(model, o);
  const SplitScore score = scoreServed(model, o.data, &r.scoredOn);
  r.psnr = score.psnr;
  r.ssim = score.ssim;
  log.recordVal(r.iterations, score.psnr, score.ssim);
  log.plot("refinement: training loss and PSNR (per-node motion)");
  r.nodesAfter = model.bundle.tree.size();
  const std::string problem = model.bundle.validate();
  if (!problem.empty()) throw std::runtime_error("refine: the hierarchy is not a valid bundle: " + problem);
  const MovingSubtree moving =
      movingSubtree(*source, model.bundle.tree, model.bundle.cloud.nodeIds, model.bundle.ranges.position, times);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  openStageFolder(folder);
  networks::writeModel(folder.string(), model);
  StagedFiles files(folder);
  writeText(files, kOperations, operations);
  writeText(files, "hierarchy_final.dot", toDot(model.bundle.tree, model.bundle.sceneName + ": refined hierarchy"));
  json nodes = json::array();
  for (const MotionNode& n : model.bundle.tree.nodes())
    nodes.push_back({{"id", n.id}, {"parent", n.parent}, {"edge", edgeTypeName(n.edge)}, {"gaussians", n.gaussians}});
  const json report = {{"stage", "refine"},
                       {"rounds", rounds},
                       {"converged", r.converged},
                       {"operations", r.operations},
                       {"nodes_before", r.nodesBefore},
                       {"nodes_after", r.nodesAfter},
                       {"iterations", r.iterations},
                       {"train_psnr", r.trainPsnr},
                       {"scored_on", r.scoredOn},
                       {"psnr", r.psnr},
                       {"ssim", r.ssim},
                       {"moving",
                        {{"threshold", moving.threshold},
                         {"node", moving.node},
                         {"moving_share", moving.movingShare},
                         {"still_share", moving.stillShare}}},
                       {"nodes", nodes},
                       {"flattening", flattening},
                       {"seconds", r.seconds}};
  writeText(files, "refine.json", report.dump(2) + "\n");
  writeText(files, kStageManifest, json{{"stage", "refine"}, {"complete", true}}.dump(2) + "\n");
  files.commit();
  fs::remove(folder / kProgress, ec);
  return r;
}

}  // namespace mhg::train
