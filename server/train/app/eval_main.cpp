// mhg-eval: scores a trained model on a dataset split (PSNR, SSIM) and renders its views.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "mhg/math/parse.h"
#include "mhg/scene/format_error.h"
#include "mhg/splat/image_io.h"
#include "mhg/train/deform_trainer.h"
#include "mhg/train/image_tensor.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  CLI::App app{"mhg-eval: PSNR and SSIM of a trained model on a dataset split, and its renders"};
  std::string model, data, split = "val", renderOut, background = "0,0,0";
  bool json = false;
  int downscale = 1;
  app.add_option("--model", model, "trained model (mhg-train's --out folder)")->required();
  app.add_option("--data", data, "D-NeRF/Blender dataset folder")->required()->check(CLI::ExistingDirectory);
  app.add_option("--split", split, "val or test (or train)")->check(CLI::IsMember({"train", "val", "test"}))->capture_default_str();
  app.add_flag("--json", json, "print JSON");
  app.add_option("--render-out", renderOut,
                 "write the renders as PNGs named after the dataset's frames, and side_by_side.png (ground truth, "
                 "prediction, error)");
  app.add_option("--background", background, "background r,g,b (as trained)")->capture_default_str();
  app.add_option("--downscale", downscale, "image downscale factor (as trained)")->check(CLI::Range(1, 64))->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  mhg::Vec3f bg;
  if (!mhg::parseColor(background, &bg)) {
    std::fprintf(stderr, "mhg-eval: --background: '%s' is not r,g,b with each in [0, 1]\n", background.c_str());
    return 2;
  }
  try {
    const mhg::train::DeformModel m = mhg::train::loadDeformModel(model);
    mhg::dataset::ReadOptions ro;
    ro.background = bg;
    ro.downscale = downscale;
    ro.masks = false;
    const mhg::dataset::Split s = mhg::dataset::readSplit(data, split, ro);
    if (!renderOut.empty()) fs::create_directories(renderOut);
    std::vector<torch::Tensor> strip;
    const mhg::train::SplitScore score = mhg::train::evaluate(m, s, ro.background, [&](size_t k, const torch::Tensor& pred) {
      if (renderOut.empty()) return;
      const mhg::dataset::View& v = s.views[k];
      mhg::splat::writePng((fs::path(renderOut) / (fs::path(v.name).filename().string() + ".png")).string(), mhg::train::toImage(pred));
      // Ground truth over prediction over their error for up to six views, side by side.
      if (k % std::max<size_t>(1, s.views.size() / 6) == 0 && strip.size() < 6) {
        const torch::Tensor gt = mhg::train::imageTensor(v.image), gap = torch::ones({2, v.image.width, 3});
        strip.push_back(torch::cat({gt, gap, pred, gap, mhg::train::errorHeatmap(gt, pred)}, 0));
      }
    });
    if (!renderOut.empty() && !strip.empty()) {
      std::vector<torch::Tensor> cols;
      for (const auto& c : strip) {
        cols.push_back(c);
        cols.push_back(torch::ones({c.size(0), 2, 3}));
      }
      cols.pop_back();
      mhg::splat::writePng((fs::path(renderOut) / "side_by_side.png").string(), mhg::train::toImage(torch::cat(cols, 1)));
    }
    nlohmann::json views = nlohmann::json::array();
    for (size_t k = 0; k < s.views.size(); ++k)
      views.push_back({{"frame", s.views[k].name}, {"time", s.views[k].time}, {"psnr", score.viewPsnr[k]}, {"ssim", score.viewSsim[k]}});
    const nlohmann::json out = {{"split", split}, {"views", s.views.size()}, {"psnr", score.psnr}, {"ssim", score.ssim},
                                {"iteration", m.iteration}, {"gaussians", m.gaussians.size()},
                                {"low_pass", m.profile.lowPass}, {"per_view", views}};
    if (json) std::printf("%s\n", out.dump().c_str());
    else std::printf("%s: %zu views, PSNR %.2f dB, SSIM %.4f (model at iteration %d, %lld Gaussians, low-pass %g px^2)\n",
                     split.c_str(), s.views.size(), score.psnr, score.ssim, m.iteration,
                     static_cast<long long>(m.gaussians.size()), m.profile.lowPass);
  } catch (const mhg::FormatError& e) {
    std::fprintf(stderr, "mhg-eval: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mhg-eval: %s\n", e.what());
    return 1;
  }
  return 0;
}
