// The decompose stage (paper Sec. 3.3): OUT/init trained on the images (decomposition.h).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "decomposition.h"
#include "mhg/dataset/dnerf.h"
#include "mhg/hierarchy/dot.h"
#include "mhg/networks/model.h"
#include "mhg/scene/format_error.h"
#include "mhg/train/hierarchy_stages.h"
#include "mhg/train/memory.h"
#include "stage_folder.h"
#include "training_log.h"

namespace mhg::train {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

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
    first = std::min(readProgress(folder, "iteration"), o.profile.decomposeIterations);
    startModel = networks::readModel(folder.string());
    if (o.progress) std::fprintf(stderr, "decompose: resuming at iteration %d\n", first);
  }
  if (o.progress)
    std::fprintf(stderr, "decompose: %d nodes, %zu Gaussians, %d iterations\n", startModel.bundle.tree.size(),
                 startModel.bundle.cloud.size(), o.profile.decomposeIterations);
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw FormatError(folder.string(), "cannot create folder: " + ec.message());
  TrainingLog log(folder);
  if (first > 0)
    log.resumeAt(first);
  else
    log.start();
  const bool masks = usesMasks(o) && o.profile.maskWeight > 0;
  const TrainingImages images = TrainingImages::read(o.data, masks);
  const std::vector<int> maskIds = masks ? maskIdsOfNodes(startModel, images.split) : std::vector<int>{};
  Decomposition d(o, std::move(startModel), images, log, first, o.profile.decomposeIterations, 0);
  d.useMasks(maskIds);
  r.iterations = d.run("decompose", &r.trainPsnr);
  r.interrupted = r.iterations < o.profile.decomposeIterations;

  networks::Model model = d.result();
  model.bundle.provenance = provenanceOf(initModel, o, r.iterations).dump();
  json flattening = nullptr;
  if (!r.interrupted) {  // the served motion on unseen views
    flattening = flattenServed(model, o);
    const SplitScore score = scoreServed(model, o.data, &r.scoredOn);
    r.psnr = score.psnr;
    r.ssim = score.ssim;
    log.recordVal(r.iterations, score.psnr, score.ssim);
    log.plot("decomposition: training loss and PSNR (per-node motion)");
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
  writeText(files, "hierarchy_decompose.dot",
            toDot(model.bundle.tree, model.bundle.sceneName + ": decomposed hierarchy"));
  const json report = {{"stage", "decompose"},
                       {"iterations", r.iterations},
                       {"train_psnr", r.trainPsnr},
                       {"scored_on", r.scoredOn},
                       {"psnr", r.psnr},
                       {"ssim", r.ssim},
                       {"gaussians", model.bundle.cloud.size()},
                       {"nodes", model.bundle.tree.size()},
                       {"flattening", flattening},
                       {"seconds", r.seconds}};
  writeText(files, "decompose.json", report.dump(2) + "\n");
  writeText(files, kStageManifest, json{{"stage", "decompose"}, {"complete", true}}.dump(2) + "\n");
  files.commit();
  fs::remove(folder / kProgress, ec);
  return r;
}

}  // namespace mhg::train
