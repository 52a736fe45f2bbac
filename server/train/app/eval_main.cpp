// mhg-eval: scores a trained model (a deform stage or a model bundle) on a dataset split (PSNR,
// SSIM; a bundle also by its parts, where the dataset has the true ones) and renders its views.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "mhg/cli/progress_bar.h"
#include "mhg/dataset/orbit_path.h"
#include "mhg/imaging/png.h"
#include "mhg/math/parse.h"
#include "mhg/scene/format_error.h"
#include "mhg/scene/ply.h"
#include "mhg/train/bundle_evaluation.h"
#include "mhg/train/deform_trainer.h"
#include "mhg/train/image_tensor.h"
#include "mhg/train/rasterize.h"

namespace fs = std::filesystem;

namespace {

// The model from views it was not trained on: `frames` renders round the split's look-at point
// as time runs from 0 to 1, and a sheet of eight of them.
void renderOrbit(const mhg::train::DeformModel& m, const mhg::dataset::Split& split, const mhg::Vec3f& background,
                 int frames, const std::string& dir) {
  mhg::train::RasterOptions options;
  options.background = background;
  options.lowPass = static_cast<float>(m.profile.lowPass);
  const std::vector<mhg::Camera> path = mhg::dataset::orbitPath(split, frames);
  std::vector<torch::Tensor> sheet;
  mhg::cli::ProgressBar bar("orbit", frames, "frames");
  torch::NoGradGuard guard;
  for (int k = 0; k < frames; ++k) {
    const torch::Tensor image = mhg::train::rasterize(m.at(static_cast<double>(k) / (frames - 1)), path[k], options);
    char name[32];
    std::snprintf(name, sizeof name, "orbit_%03d.png", k);
    mhg::writePng((fs::path(dir) / name).string(), mhg::train::toImage(image));
    if (sheet.size() < 8 && k * 8 >= static_cast<int>(sheet.size()) * frames) sheet.push_back(image);
    bar.update(k + 1);
  }
  mhg::writePng((fs::path(dir) / "orbit_sheet.png").string(), mhg::train::toImage(mhg::train::tile(sheet, 1)));
}

// Per true part: the label matched to it and their IoU.
nlohmann::json partsJson(const mhg::cluster::PartMatch& m) {
  nlohmann::json parts = nlohmann::json::array();
  for (size_t k = 0; k < m.truthLabels.size(); ++k)
    parts.push_back({{"true_node", m.truthLabels[k]}, {"node", m.matched[k]}, {"iou", m.iou[k]}});
  return parts;
}

struct BundleRequest {
  std::string dir, data, split, renderOut, motion;
  bool json = false;
  mhg::Vec3f background = mhg::Vec3f::Zero();
  int downscale = 1;
};

// A model bundle: its Gaussians moved by the hierarchy, scored on the split, and its parts
// against the true ones where the dataset has them (DATA/gt/parts, mhg-synth's).
int evaluateBundleDir(const BundleRequest& q) {
  const mhg::networks::Model model = mhg::networks::readModel(q.dir);
  const nlohmann::json prov =
      nlohmann::json::parse(model.bundle.provenance.empty() ? "{}" : model.bundle.provenance, nullptr, false);
  std::string data = q.data;
  if (data.empty() && prov.is_object() && prov.contains("data") && prov["data"].is_string()) data = prov["data"];
  if (data.empty() || !fs::is_directory(data)) {
    std::fprintf(stderr, "mhg-eval: the bundle's dataset '%s' is not there; give --data\n", data.c_str());
    return 2;
  }
  mhg::train::BundleRenderOptions ro;
  ro.background = q.background;
  if (prov.is_object() && prov.contains("low_pass") && prov["low_pass"].is_number())
    ro.lowPass = prov["low_pass"].get<float>();
  const mhg::networks::MotionMode mode =
      q.motion == "per-gaussian" ? mhg::networks::MotionMode::PerGaussian : mhg::networks::MotionMode::PerNode;
  const mhg::train::BundlePoser poser(model, mode);
  mhg::dataset::ReadOptions read;
  read.background = q.background;
  read.downscale = q.downscale;
  const fs::path parts = fs::path(data) / "gt" / "parts";
  read.masks = fs::is_directory(parts / q.split);
  read.maskRoot = parts.string();
  const mhg::dataset::Split s = mhg::dataset::readSplit(data, q.split, read);
  if (!q.renderOut.empty()) fs::create_directories(q.renderOut);
  mhg::cli::ProgressBar bar(q.split, static_cast<int64_t>(s.views.size()), "views");
  std::vector<torch::Tensor> strip;
  mhg::splat::RenderOptions paint;
  paint.background = ro.background;
  paint.lowPass = ro.lowPass;
  const mhg::train::SplitScore score =
      mhg::train::evaluateBundle(poser, s, ro, [&](size_t k, const torch::Tensor& pred) {
        bar.update(static_cast<int64_t>(k) + 1);
        if (q.renderOut.empty()) return;
        const mhg::dataset::View& v = s.views[k];
        mhg::writePng((fs::path(q.renderOut) / (fs::path(v.name).filename().string() + ".png")).string(),
                      mhg::train::toImage(pred));
        // Ground truth over the render over the Gaussians in their nodes' colours, up to six views.
        if (k % std::max<size_t>(1, s.views.size() / 6) == 0 && strip.size() < 6) {
          mhg::GaussianCloud posed = poser.at(v.time);
          posed.paintByNode(model.bundle.tree.colors());
          const torch::Tensor byNode = mhg::train::imageTensor(mhg::splat::render(posed, v.camera, paint));
          strip.push_back(mhg::train::tile({mhg::train::imageTensor(v.image), pred, byNode}, 0));
        }
      });
  bar.finish();
  if (!strip.empty())
    mhg::writePng((fs::path(q.renderOut) / "side_by_side.png").string(),
                  mhg::train::toImage(mhg::train::tile(strip, 1)));
  const mhg::MotionTree& tree = model.bundle.tree;
  nlohmann::json out = {{"split", q.split},
                        {"views", s.views.size()},
                        {"motion", q.motion},
                        {"psnr", score.psnr},
                        {"ssim", score.ssim},
                        {"psnr_off_silhouette", score.psnrOffBand},
                        {"nodes", tree.size()},
                        {"layers", tree.layerCount()},
                        {"gaussians", model.bundle.cloud.size()},
                        {"low_pass", ro.lowPass},
                        {"data", fs::absolute(data).string()}};
  nlohmann::json views = nlohmann::json::array();
  for (size_t k = 0; k < s.views.size(); ++k)
    views.push_back({{"frame", s.views[k].name},
                     {"time", s.views[k].time},
                     {"psnr", score.viewPsnr[k]},
                     {"ssim", score.viewSsim[k]}});
  out["per_view"] = views;
  std::string partsLine;
  if (s.maskLevels() > 0) {
    const mhg::train::PartScore p = mhg::train::scoreBundleParts(poser, s, ro);
    out["miou"] = p.match.meanIoU;
    out["miou_level"] = p.level;
    out["parts"] = partsJson(p.match);
    char line[96];
    std::snprintf(line, sizeof line, ", parts mIoU %.3f (level %d)", p.match.meanIoU, p.level);
    partsLine = line;
  }
  if (q.json)
    std::printf("%s\n", out.dump().c_str());
  else
    std::printf("%s (%s): %zu views, PSNR %.2f dB, SSIM %.4f%s; %d nodes in %d layers, %zu Gaussians\n",
                q.split.c_str(), q.motion.c_str(), s.views.size(), score.psnr, score.ssim, partsLine.c_str(),
                tree.size(), tree.layerCount(), model.bundle.cloud.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mhg-eval: PSNR and SSIM of a trained model on a dataset split, and its renders"};
  std::string model, data, split = "val", renderOut, background;
  bool json = false;
  int downscale = 0, orbit = 0;
  std::string exportPly;
  double atTime = 0.0;
  std::string bundle, motion = "per-node";
  bool partsCeiling = false;
  auto* modelOpt = app.add_option("--model", model, "trained deform stage (mhg-train's --out folder)");
  app.add_option("--bundle", bundle, "a model bundle instead (mhg-train's OUT/bundle, what mhg-server --model serves)")
      ->excludes(modelOpt)
      ->check(CLI::ExistingDirectory);
  app.add_option("--motion", motion,
                 "how a bundle's hierarchy moves its Gaussians: per-node (as served) or per-gaussian (as trained)")
      ->check(CLI::IsMember({"per-node", "per-gaussian"}))
      ->capture_default_str();
  app.add_option("--data", data, "D-NeRF/Blender dataset folder (default: the one the model was trained on)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--split", split, "val or test (or train)")
      ->check(CLI::IsMember({"train", "val", "test"}))
      ->capture_default_str();
  app.add_flag("--json", json, "print JSON");
  app.add_option("--render-out", renderOut,
                 "write the renders as PNGs named after the dataset's frames, and side_by_side.png (ground truth, "
                 "prediction, and the error; for a bundle its Gaussians in their nodes' colours)");
  app.add_option("--orbit", orbit,
                 "also render N frames on a circle round the scene while time runs from 0 to 1 (orbit_NNN.png and "
                 "orbit_sheet.png in --render-out)")
      ->check(CLI::Range(2, 3600));
  app.add_flag(
      "--parts-ceiling", partsCeiling,
      "with --model on a dataset with true parts (DATA/gt/parts): also score the best parts these Gaussians and "
      "this motion allow (each Gaussian labelled with the true part it draws most in the training views)");
  app.add_option("--export-ply", exportPly, "also write the Gaussians at --at-time as an INRIA 3DGS PLY");
  app.add_option("--at-time", atTime, "time for --export-ply")->check(CLI::Range(0.0, 1.0))->capture_default_str();
  app.add_option("--background", background, "background r,g,b (default: the model's, as it was trained)");
  app.add_option("--downscale", downscale, "image downscale factor (default: the model's)")->check(CLI::Range(1, 64));
  CLI11_PARSE(app, argc, argv);
  if (model.empty() == bundle.empty()) {
    std::fprintf(stderr, "mhg-eval: give --model (a deform stage) or --bundle (a model bundle)\n");
    return 2;
  }
  if (!bundle.empty() && (orbit > 0 || !exportPly.empty() || partsCeiling)) {
    std::fprintf(stderr,
                 "mhg-eval: --orbit, --export-ply and --parts-ceiling are for --model; mhg-render draws bundles\n");
    return 2;
  }
  if (orbit > 0 && renderOut.empty()) {
    std::fprintf(stderr, "mhg-eval: --orbit needs --render-out (where its frames go)\n");
    return 2;
  }
  mhg::Vec3f bg;
  if (!background.empty() && !mhg::parseColor(background, &bg)) {
    std::fprintf(stderr, "mhg-eval: --background: '%s' is not r,g,b with each in [0, 1]\n", background.c_str());
    return 2;
  }
  try {
    if (!bundle.empty())
      return evaluateBundleDir({bundle, data, split, renderOut, motion, json,
                                background.empty() ? mhg::Vec3f::Zero() : bg, downscale ? downscale : 1});
    const mhg::train::DeformModel m = mhg::train::loadDeformModel(model);
    // Scored as it was trained unless told otherwise: another background or size would
    // quietly give another number.
    if (data.empty()) data = m.data;
    if (data.empty() || !fs::is_directory(data)) {
      std::fprintf(stderr, "mhg-eval: the model's dataset '%s' is not there; give --data\n", m.data.c_str());
      return 2;
    }
    mhg::dataset::ReadOptions ro;
    ro.background = background.empty() ? m.background : bg;
    ro.downscale = downscale ? downscale : m.downscale;
    ro.masks = false;
    const mhg::dataset::Split s = mhg::dataset::readSplit(data, split, ro);
    if (!renderOut.empty()) fs::create_directories(renderOut);
    std::vector<torch::Tensor> strip;
    mhg::cli::ProgressBar bar(split, static_cast<int64_t>(s.views.size()), "views");
    const mhg::train::SplitScore score =
        mhg::train::evaluate(m, s, ro.background, [&](size_t k, const torch::Tensor& pred) {
          bar.update(static_cast<int64_t>(k) + 1);
          if (renderOut.empty()) return;
          const mhg::dataset::View& v = s.views[k];
          mhg::writePng((fs::path(renderOut) / (fs::path(v.name).filename().string() + ".png")).string(),
                        mhg::train::toImage(pred));
          // Ground truth over prediction over their error for up to six views, side by side.
          if (k % std::max<size_t>(1, s.views.size() / 6) == 0 && strip.size() < 6) {
            const torch::Tensor gt = mhg::train::imageTensor(v.image);
            strip.push_back(mhg::train::tile({gt, pred, mhg::train::errorHeatmap(gt, pred)}, 0));
          }
        });
    bar.finish();
    if (!renderOut.empty() && !strip.empty())
      mhg::writePng((fs::path(renderOut) / "side_by_side.png").string(),
                    mhg::train::toImage(mhg::train::tile(strip, 1)));
    if (orbit > 0) renderOrbit(m, s, ro.background, orbit, renderOut);
    if (!exportPly.empty()) mhg::writePly(exportPly, m.cloudAt(atTime));
    nlohmann::json views = nlohmann::json::array();
    for (size_t k = 0; k < s.views.size(); ++k)
      views.push_back({{"frame", s.views[k].name},
                       {"time", s.views[k].time},
                       {"psnr", score.viewPsnr[k]},
                       {"ssim", score.viewSsim[k]}});
    nlohmann::json out = {{"split", split},
                          {"views", s.views.size()},
                          {"psnr", score.psnr},
                          {"ssim", score.ssim},
                          {"psnr_off_silhouette", score.psnrOffBand},
                          {"silhouette_error_share", score.bandShare},
                          {"silhouette_pixels", score.bandPixels},
                          {"iteration", m.iteration},
                          {"gaussians", m.gaussians.size()},
                          {"low_pass", m.profile.lowPass},
                          {"data", fs::absolute(data).string()},
                          {"background", {ro.background.x(), ro.background.y(), ro.background.z()}},
                          {"downscale", ro.downscale},
                          {"per_view", views}};
    std::string ceilingLine;
    if (partsCeiling) {
      const fs::path parts = fs::path(data) / "gt" / "parts";
      if (!fs::is_directory(parts / "train") || !fs::is_directory(parts / split)) {
        std::fprintf(stderr,
                     "mhg-eval: --parts-ceiling needs the true parts in %s/{train,%s} (mhg-synth writes them)\n",
                     parts.string().c_str(), split.c_str());
        return 2;
      }
      mhg::dataset::ReadOptions withParts = ro;
      withParts.masks = true;
      withParts.maskRoot = parts.string();
      const std::unique_ptr<mhg::train::DeformationSource> source = mhg::train::openLearnedSource(model);
      mhg::train::BundleRenderOptions bo;
      bo.background = ro.background;
      bo.lowPass = source->lowPass();
      const mhg::train::PartScore c =
          mhg::train::partsCeiling(*source, mhg::dataset::readSplit(data, "train", withParts),
                                   mhg::dataset::readSplit(data, split, withParts), bo);
      out["parts_ceiling"] = {{"miou", c.match.meanIoU}, {"level", c.level}, {"parts", partsJson(c.match)}};
      char line[160];
      std::snprintf(line, sizeof line,
                    "; parts ceiling mIoU %.3f (level %d, each Gaussian the true part it draws most in train)",
                    c.match.meanIoU, c.level);
      ceilingLine = line;
    }
    if (json)
      std::printf("%s\n", out.dump().c_str());
    else
      std::printf(
          "%s: %zu views, PSNR %.2f dB, SSIM %.4f; off the 1-px silhouette band %.2f dB (the band: %.0f%% of "
          "the error on %.1f%% of the pixels) (model at iteration %d, %lld Gaussians, low-pass %g px^2)%s\n",
          split.c_str(), s.views.size(), score.psnr, score.ssim, score.psnrOffBand, 100 * score.bandShare,
          100 * score.bandPixels, m.iteration, static_cast<long long>(m.gaussians.size()), m.profile.lowPass,
          ceilingLine.c_str());
  } catch (const mhg::FormatError& e) {
    std::fprintf(stderr, "mhg-eval: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mhg-eval: %s\n", e.what());
    return 1;
  }
  return 0;
}
