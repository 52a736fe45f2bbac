// mhg-train: the reconstruction pipeline (design section 7): deformable Gaussians
// (`--stages deform`), then the motion hierarchy over them (`init`, `decompose`, `refine`),
// published as OUT/bundle.
#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

#include "mhg/math/parse.h"
#include "mhg/train/deform_trainer.h"
#include "mhg/train/dgs_import.h"
#include "mhg/train/hierarchy_stages.h"

namespace {

std::atomic<bool> interruptRequested{false};

// The first Ctrl-C (or SIGTERM) asks the trainer to save and stop; SA_RESETHAND makes a second
// one end the process at once, and a save that is cut short leaves the last checkpoint whole.
void requestInterrupt(int) { interruptRequested = true; }

void catchInterrupts() {
  struct sigaction sa {};
  sa.sa_handler = requestInterrupt;
  sa.sa_flags = SA_RESETHAND;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mhg-train: reconstruct a motion hierarchical Gaussian from a monocular video (D-NeRF dataset)"};
  app.footer(
      "deform writes OUT/deform/ (or imports it from DGS with --import-dgs): the model (model.json, gaussians.pt/.ply, deform.pt), log.csv, val.csv, curve.png "
      "and a preview per checkpoint. Ctrl-C saves a checkpoint of the current iteration and exits with 130; the same "
      "command with --resume continues. init writes OUT/init/ (a model bundle, init.json, hierarchy_init.dot) from "
      "OUT/deform or, with --deform-source gt, from DATA/gt; decompose trains OUT/init's node networks and Gaussians on the images (OUT/decompose/, "
      "decompose_iterations; Ctrl-C keeps the iteration reached for --resume); refine runs refine_rounds rounds of "
      "refinement on OUT/decompose, each followed by refine_iterations of decomposition (OUT/refine/: the bundle, "
      "refine.json, operations.jsonl, hierarchy_final.dot); the last hierarchy stage run is copied to OUT/bundle, "
      "what mhg-server --model serves.");
  mhg::train::TrainOptions o;
  std::string profile = "fast", stages = "deform", source = "learned", background = "0,0,0";
  std::string importDgs;
  int iterations = 0, shDegree = -1, dgsIteration = -1;
  int64_t maxGaussians = 0;
  app.add_option("--data", o.data, "D-NeRF/Blender dataset folder")->required()->check(CLI::ExistingDirectory);
  app.add_option("--out", o.out, "output folder")->required();
  app.add_option("--profile", profile, "fast (a 2-core CPU) or paper (DGS sizes, for a GPU)")
      ->check(CLI::IsMember({"fast", "paper"}))->capture_default_str();
  app.add_option("--stages", stages, "comma-separated stages, run in order: deform, init, decompose, refine")->capture_default_str();
  app.add_option("--deform-source", source, "where init reads motion from: learned (OUT/deform) or gt (DATA/gt of a mhg-synth dataset)")
      ->check(CLI::IsMember({"learned", "gt"}))->capture_default_str();
  app.add_option("--import-dgs", importDgs,
                 "the deform stage from a DGS model folder (point_cloud/iteration_N/point_cloud.ply, "
                 "deform/iteration_N/deform.pth) instead of training it")
      ->check(CLI::ExistingDirectory);
  app.add_option("--dgs-iteration", dgsIteration, "the iteration N to import (default: the latest with both files)")
      ->check(CLI::Range(0, 100000000));
  auto* overwrite =
      app.add_flag("--overwrite", o.overwrite, "start over in an --out that holds a model (it is refused otherwise)");
  app.add_flag("--resume", o.resume, "continue from the last checkpoint in --out (a folder without one starts from scratch)")
      ->excludes(overwrite);
  app.add_option("--iterations", iterations, "run exactly this many iterations, the profile's phases scaled to fit")->check(CLI::Range(1, 10000000));
  app.add_option("--sh-degree", shDegree, "override the profile's SH degree")->check(CLI::Range(0, 3));
  app.add_option("--max-gaussians", maxGaussians, "override the profile's Gaussian budget")->check(CLI::Range(int64_t{1000}, int64_t{100000000}));
  app.add_option("--background", background, "background colour r,g,b for transparent images and renders")->capture_default_str();
  app.add_option("--downscale", o.downscale, "downscale the images by this integer factor")->check(CLI::Range(1, 64))->capture_default_str();
  app.add_option("--threads", o.threads, "threads (0: every core)")->check(CLI::Range(0, 1024))->capture_default_str();
  app.add_option("--seed", o.seed, "random seed")->capture_default_str();
  std::vector<std::string> sets;
  bool showProfile = false;
  app.add_option("--set", sets, "override a profile field, name=value (repeatable; --show-profile lists them)");
  app.add_flag("--show-profile", showProfile, "print the profile's fields after the overrides and exit");
  std::string box = "-1.3,-1.3,-1.3,1.3,1.3,1.3";
  app.add_option("--init-box", box, "box x0,y0,z0,x1,y1,z1 the initial Gaussians are drawn in (D-NeRF's cube)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  if (!mhg::parseColor(background, &o.background)) {
    std::fprintf(stderr, "mhg-train: --background: '%s' is not r,g,b with each in [0, 1]\n", background.c_str());
    return 2;
  }
  double b[6];
  char tail;
  if (std::sscanf(box.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf%c", &b[0], &b[1], &b[2], &b[3], &b[4], &b[5], &tail) != 6 ||
      !(b[0] < b[3] && b[1] < b[4] && b[2] < b[5])) {
    std::fprintf(stderr, "mhg-train: --init-box: '%s' is not x0,y0,z0,x1,y1,z1 with x0 < x1, y0 < y1, z0 < z1\n", box.c_str());
    return 2;
  }
  o.boundsMin = mhg::Vec3(b[0], b[1], b[2]);
  o.boundsMax = mhg::Vec3(b[3], b[4], b[5]);
  std::set<std::string> wanted;
  std::stringstream ss(stages);
  for (std::string s; std::getline(ss, s, ',');) wanted.insert(s);
  for (const std::string& s : wanted)
    if (s != "deform" && s != "init" && s != "decompose" && s != "refine") {
      std::fprintf(stderr, "mhg-train: unknown stage '%s' (deform, init, decompose, refine)\n", s.c_str());
      return 2;
    }
  if (wanted.empty()) {
    std::fprintf(stderr, "mhg-train: --stages names no stage\n");
    return 2;
  }
  if (!importDgs.empty() && !wanted.count("deform")) {
    std::fprintf(stderr, "mhg-train: --import-dgs is the deform stage: add deform to --stages\n");
    return 2;
  }
  if (dgsIteration >= 0 && importDgs.empty()) {
    std::fprintf(stderr, "mhg-train: --dgs-iteration needs --import-dgs\n");
    return 2;
  }
  if (source == "gt" && wanted.count("deform")) {
    std::fprintf(stderr, "mhg-train: --deform-source gt takes the motion from DATA/gt: leave deform out of --stages\n");
    return 2;
  }
  try {
    o.profile = mhg::train::TrainProfile::named(profile);
    if (shDegree >= 0) o.profile.shDegree = shDegree;
    if (maxGaussians > 0) o.profile.maxGaussians = maxGaussians;
    if (iterations > 0) o.profile = o.profile.scaledTo(iterations);
    for (const std::string& kv : sets) {
      const size_t eq = kv.find('=');
      if (eq == std::string::npos) throw std::invalid_argument("--set '" + kv + "' is not name=value");
      o.profile.set(kv.substr(0, eq), kv.substr(eq + 1));
    }
    o.profile.validate();
    if (showProfile) {
      std::printf("profile %s\n", o.profile.name.c_str());
      for (const std::string& f : o.profile.fields()) std::printf("  %s\n", f.c_str());
      return 0;
    }
    catchInterrupts();
    o.shouldStop = [](int) { return interruptRequested.load(); };
    if (!importDgs.empty()) {
      const mhg::train::ImportResult r = mhg::train::importDgs(importDgs, dgsIteration, o);
      const mhg::train::DeformNetConfig& n = r.checkpoint.model.profile.network;
      const bool white = r.checkpoint.whiteBackground;
      if (white != (o.background == mhg::Vec3f::Ones()))
        std::fprintf(stderr, "mhg-train: note: DGS trained on a %s background (cfg_args); --background %s is what scores use\n",
                     white ? "white" : "black", background.c_str());
      std::printf("deform: %s DGS iteration %d: %lld Gaussians, SH degree %d, network %d x %d%s -> %s\n",
                  r.kept ? "kept the import of" : "imported", r.checkpoint.iteration,
                  static_cast<long long>(r.checkpoint.model.gaussians.size()), r.checkpoint.model.profile.shDegree,
                  n.layers, n.width,
                  n.timeNetWidth ? (" with a time network " + std::to_string(n.timeNetWidth) + " -> " +
                                    std::to_string(n.timeNetOutputs)).c_str() : "",
                  r.folder.c_str());
    } else if (wanted.count("deform")) {
      const mhg::train::TrainResult r = mhg::train::trainDeform(o);
      if (r.interrupted && !std::filesystem::exists(std::filesystem::path(r.folder) / "model.json")) {
        std::fprintf(stderr, "mhg-train: interrupted before the first iteration; nothing was saved\n");
        return 130;
      }
      if (r.interrupted) {
        std::fprintf(stderr,
                     "mhg-train: interrupted at iteration %d of %d; %s holds its checkpoint: the same command with "
                     "--resume continues\n",
                     r.iterations, r.planned, r.folder.c_str());
        return 130;
      }
      std::printf("deform: %d iterations in %.0f s, %lld Gaussians, train PSNR %.2f dB, val PSNR %.2f dB, SSIM %.3f -> %s\n",
                  r.iterations, r.seconds, static_cast<long long>(r.gaussians), r.trainPsnr, r.valPsnr, r.valSsim,
                  r.folder.c_str());
    }
    mhg::train::HierarchyOptions h;
    h.data = o.data;
    h.out = o.out;
    h.groundTruth = source == "gt";
    h.profile = o.profile;
    h.resume = o.resume;
    h.overwrite = o.overwrite;
    h.threads = o.threads;
    h.seed = o.seed;
    h.shouldStop = o.shouldStop;
    if (wanted.count("init")) {
      const mhg::train::InitResult r = mhg::train::runInitStage(h);
      if (!r.kept)
        std::printf("init: %d nodes in %d layers from %d times in %.0f s (networks within %.2f deg, %.4f of S) -> %s\n",
                    r.nodes, r.layers, r.times, r.seconds, r.fit.maxRotationErrorDeg, r.fit.maxPositionError,
                    r.folder.c_str());
      std::printf("bundle: %s\n", mhg::train::publishBundle(o.out, "init").c_str());
    }
    if (wanted.count("decompose")) {
      const mhg::train::DecomposeResult r = mhg::train::runDecomposeStage(h);
      if (r.interrupted) {
        std::fprintf(stderr,
                     "mhg-train: decompose interrupted at iteration %d of %d; %s holds it: the same command with "
                     "--resume continues\n",
                     r.iterations, h.profile.decomposeIterations, r.folder.c_str());
        return 130;
      }
      if (!r.kept)
        std::printf("decompose: %d iterations in %.0f s, train PSNR %.2f dB, %s PSNR %.2f dB, SSIM %.3f (as served) -> %s\n",
                    r.iterations, r.seconds, r.trainPsnr, r.scoredOn.c_str(), r.psnr, r.ssim, r.folder.c_str());
      std::printf("bundle: %s\n", mhg::train::publishBundle(o.out, "decompose").c_str());
    }
    if (wanted.count("refine")) {
      const mhg::train::RefineResult r = mhg::train::runRefineStage(h);
      if (r.interrupted) {
        std::fprintf(stderr,
                     "mhg-train: refine interrupted at iteration %d of %d; %s holds it: the same command with "
                     "--resume continues\n",
                     r.iterations, h.profile.refineRounds * h.profile.refineIterations, r.folder.c_str());
        return 130;
      }
      if (!r.kept)
        std::printf("refine: %d rounds (%s), %zu operations, %d -> %d nodes, %d iterations in %.0f s, %s PSNR %.2f dB, "
                    "SSIM %.3f (as served) -> %s\n",
                    r.rounds, r.converged ? "converged" : "all run", r.operations, r.nodesBefore, r.nodesAfter,
                    r.iterations, r.seconds, r.scoredOn.c_str(), r.psnr, r.ssim, r.folder.c_str());
      std::printf("bundle: %s\n", mhg::train::publishBundle(o.out, "refine").c_str());
    }
  } catch (const std::invalid_argument& e) {  // a bad --set or profile, or an --out that holds a model
    std::fprintf(stderr, "mhg-train: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mhg-train: %s\n", e.what());
    return 1;
  }
  return 0;
}
