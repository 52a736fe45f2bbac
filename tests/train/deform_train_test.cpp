// Deformable-Gaussian training on a tiny synthetic dataset: the loss falls, checkpoints
// resume, the saved model loads and scores, and broken models are named.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>

#include "../support/temp_dir.h"
#include "mhg/dataset/dnerf.h"
#include "mhg/scene/format_error.h"
#include "mhg/imaging/orbit.h"
#include "mhg/synth/scenes.h"
#include "mhg/train/deform_trainer.h"
#include "mhg/train/image_tensor.h"
#include "mhg/train/deformation_source.h"

using namespace mhg;
namespace fs = std::filesystem;

namespace {

// The pendulum as a tiny D-NeRF dataset: 12 train and 3 val views of 32x32.
void writeTinyDataset(const fs::path& dir) {
  synth::SynthOptions o;
  o.gaussians = 2000;
  o.shDegree = 0;
  const synth::SynthScene scene = synth::makeScene("pendulum", o);
  for (auto [name, count] : {std::pair<std::string, int>{"train", 12}, {"val", 3}}) {
    dataset::Split split;
    split.name = name;
    split.cameraAngleX = 0.8;
    for (int k = 0; k < count; ++k) {
      dataset::View v;
      v.name = "./" + name + "/r_" + std::to_string(k);
      v.time = static_cast<double>(k) / (count - 1);
      v.camera = OrbitView::framing(scene.boundsMin, scene.boundsMax, 0.8, 32, 32, 0.7 * k + (name == "val"), 0.3)
                     .camera(32, 32);
      splat::RenderOptions ro;
      v.image = splat::render(scene.posedCloud(v.time), v.camera, ro);
      split.views.push_back(v);
    }
    dataset::writeSplit(dir.string(), split);
  }
}

train::TrainOptions tinyOptions(const fs::path& data, const fs::path& out, int iterations) {
  train::TrainOptions o;
  o.data = data.string();
  o.out = out.string();
  o.profile = train::TrainProfile::fast();
  o.profile.iterations = iterations;
  o.profile.minPasses = 0;  // exactly `iterations`, whatever the views
  o.profile.warmup = iterations / 3;
  o.profile.densifyFrom = 20;
  o.profile.densifyUntil = iterations / 2;
  o.profile.densifyInterval = 20;
  o.profile.opacityResetInterval = 100000;
  o.profile.initialGaussians = 1500;
  o.profile.shIncreaseInterval = 50;
  o.profile.checkpointInterval = iterations;
  o.boundsMin = Vec3(-1.5, -1.5, -0.5);
  o.boundsMax = Vec3(1.5, 1.5, 2.5);
  o.progress = false;
  return o;
}

std::vector<double> loggedLoss(const fs::path& folder) {
  std::ifstream in(folder / "log.csv");
  std::string line;
  std::getline(in, line);
  std::vector<double> losses;
  while (std::getline(in, line)) {
    int it;
    double loss, p;
    if (std::sscanf(line.c_str(), "%d,%lf,%lf", &it, &loss, &p) == 3) losses.push_back(loss);
  }
  return losses;
}

}  // namespace

TEST(DeformTrainer, LossFallsAndTheModelResumesAndScores) {
  test::TempDir dir;
  writeTinyDataset(dir.path() / "data");
  const fs::path out = dir.path() / "run";
  const train::TrainResult r = train::trainDeform(tinyOptions(dir.path() / "data", out, 240));
  EXPECT_EQ(r.iterations, 240);
  const std::vector<double> losses = loggedLoss(out / "deform");
  ASSERT_GE(losses.size(), 20u);
  EXPECT_LT(losses.back(), 0.6 * losses.front()) << losses.front() << " -> " << losses.back();
  EXPECT_GT(r.valPsnr, 17.0);
  for (const char* f : {"model.json", "gaussians.ply", "gaussians.pt", "deform.pt", "curve.png", "preview_000240.png"})
    EXPECT_TRUE(fs::exists(out / "deform" / f)) << f;

  // The saved model scores as the trainer said it would.
  const train::DeformModel m = train::loadDeformModel(out.string());
  EXPECT_EQ(m.iteration, 240);
  EXPECT_EQ(m.gaussians.size(), r.gaussians);
  const dataset::Split val = dataset::readSplit((dir.path() / "data").string(), "val");
  EXPECT_NEAR(train::evaluate(m, val, Vec3f::Zero()).psnr, r.valPsnr, 1e-3);
  // Its Gaussians at a time, as a cloud (what --export-ply writes), render as the model does.
  {
    const dataset::View& v = val.views[1];
    splat::RenderOptions ro;
    ro.lowPass = static_cast<float>(m.profile.lowPass);
    const torch::Tensor ref = train::imageTensor(splat::render(m.cloudAt(v.time), v.camera, ro));
    train::RasterOptions options;
    options.lowPass = ro.lowPass;
    const torch::Tensor pred = train::rasterize(m.at(v.time), v.camera, options).detach();
    EXPECT_GT(ref.sum().item<double>(), 10.0);
    // Float and double paths can put a Gaussian on either side of the 1/255 alpha cut-off at a
    // pixel (a flip is worth about 2/255 there: 0.0049 once in CI); anything systematic shows in
    // the mean.
    EXPECT_LT((ref - pred).abs().max().item<double>(), 1e-2);
    EXPECT_LT((ref - pred).abs().mean().item<double>(), 1e-4);
  }
  // ... with the low-pass it was trained with, which the score depends on.
  EXPECT_DOUBLE_EQ(m.profile.lowPass, train::TrainProfile::fast().lowPass);
  train::DeformModel other = m;
  other.profile.lowPass = 0.3;
  EXPECT_GT(std::abs(train::evaluate(other, val, Vec3f::Zero()).psnr - r.valPsnr), 0.01);

  // Resuming continues from the checkpoint rather than starting over.
  train::TrainOptions more = tinyOptions(dir.path() / "data", out, 300);
  more.resume = true;
  more.profile.lowPass = 0.2;  // not what it was trained with
  try {
    train::trainDeform(more);
    ADD_FAILURE() << "resumed with another low-pass";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("was trained with low_pass=0.02, not 0.2"), std::string::npos) << e.what();
  }
  more.profile.lowPass = train::TrainProfile::fast().lowPass;
  more.background = Vec3f::Ones();  // nor over another background
  try {
    train::trainDeform(more);
    ADD_FAILURE() << "resumed over another background";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("(add --background 0,0,0 --downscale 1)"), std::string::npos) << e.what();
  }
  more.background = Vec3f::Zero();
  const train::TrainResult r2 = train::trainDeform(more);
  EXPECT_EQ(r2.iterations, 300);
  EXPECT_EQ(loggedLoss(out / "deform").size(), losses.size() + 6);
  EXPECT_EQ(train::loadDeformModel(out.string()).iteration, 300);
}

TEST(DeformTrainer, ARandomBackgroundRunStillFitsOverTheDatasetsOwn) {
  test::TempDir dir;
  writeTinyDataset(dir.path() / "data");
  train::TrainOptions o = tinyOptions(dir.path() / "data", dir.path() / "run", 240);
  o.profile.randomBackground = 0.5;
  const train::TrainResult r = train::trainDeform(o);
  EXPECT_GT(r.valPsnr, 17.0);  // scored over black, as the dataset was made
  const std::vector<double> losses = loggedLoss(dir.path() / "run" / "deform");
  ASSERT_GE(losses.size(), 20u);
  EXPECT_LT(losses.back(), 0.6 * losses.front());
  std::ifstream model(dir.path() / "run" / "deform" / "model.json");
  const std::string text((std::istreambuf_iterator<char>(model)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"random_background\": 0.5"), std::string::npos) << text;
}

TEST(DeformTrainer, AStoppedRunResumesToTheModelAnUnstoppedOneReaches) {
  // One thread: the multithreaded backward sums in a varying order, so only then are two runs
  // equal to the bit. Stopped at 100, a densification step (every 20 to 120).
  test::TempDir dir;
  writeTinyDataset(dir.path() / "data");
  auto options = [&](const fs::path& out) {
    train::TrainOptions o = tinyOptions(dir.path() / "data", out, 240);
    o.threads = 1;
    return o;
  };
  train::trainDeform(options(dir.path() / "whole"));

  train::TrainOptions first = options(dir.path() / "stopped");
  first.shouldStop = [](int it) { return it == 100; };
  const train::TrainResult stopped = train::trainDeform(first);
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_EQ(stopped.iterations, 100);
  EXPECT_EQ(train::loadDeformModel((dir.path() / "stopped").string()).iteration, 100) << "a checkpoint of the stop";
  for (const auto& e : fs::directory_iterator(dir.path() / "stopped" / "deform"))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path() << " left staged";
  // Log rows past the checkpoint (as a run killed after it leaves) are cut on resume.
  std::ofstream(dir.path() / "stopped" / "deform" / "log.csv", std::ios::app) << "110,0.5,20,1000,1\n";

  // A damaged trainer state is named, not half-used.
  fs::copy(dir.path() / "stopped", dir.path() / "damaged", fs::copy_options::recursive);
  std::ofstream(dir.path() / "damaged" / "deform" / "trainer_state.pt") << "truncated";
  train::TrainOptions damaged = options(dir.path() / "damaged");
  damaged.resume = true;
  try {
    train::trainDeform(damaged);
    ADD_FAILURE() << "resumed from a damaged trainer state";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("trainer_state.pt: cannot read it"), std::string::npos) << e.what();
  }

  train::TrainOptions second = options(dir.path() / "stopped");
  second.resume = true;
  const train::TrainResult resumed = train::trainDeform(second);
  EXPECT_FALSE(resumed.interrupted);
  EXPECT_EQ(resumed.iterations, 240);
  EXPECT_EQ(loggedLoss(dir.path() / "stopped" / "deform"), loggedLoss(dir.path() / "whole" / "deform"));

  const train::DeformModel a = train::loadDeformModel((dir.path() / "whole").string());
  const train::DeformModel b = train::loadDeformModel((dir.path() / "stopped").string());
  ASSERT_EQ(a.gaussians.size(), b.gaussians.size());
  EXPECT_TRUE(torch::equal(a.gaussians.means, b.gaussians.means));
  EXPECT_TRUE(torch::equal(a.gaussians.logits, b.gaussians.logits));
  EXPECT_TRUE(torch::equal(a.gaussians.shRest, b.gaussians.shRest));
  const auto pa = a.net->parameters(), pb = b.net->parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t k = 0; k < pa.size(); ++k) EXPECT_TRUE(torch::equal(pa[k], pb[k])) << "network parameter " << k;
}

TEST(DeformTrainer, AStopBeforeTheFirstIterationSavesNothing) {
  test::TempDir dir;
  writeTinyDataset(dir.path() / "data");
  train::TrainOptions o = tinyOptions(dir.path() / "data", dir.path() / "run", 240);
  o.shouldStop = [](int) { return true; };
  const train::TrainResult r = train::trainDeform(o);
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_FALSE(fs::exists(dir.path() / "run" / "deform" / "model.json"));
}

TEST(DeformTrainer, AMissingValSplitScoresTrainAndABrokenOneIsAnError) {
  test::TempDir dir;
  writeTinyDataset(dir.path() / "data");
  std::ofstream(dir.path() / "data" / "transforms_val.json") << "{";
  try {
    train::trainDeform(tinyOptions(dir.path() / "data", dir.path() / "a", 20));
    ADD_FAILURE() << "trained with a broken val split";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("transforms_val.json: bad JSON"), std::string::npos) << e.what();
  }
  fs::remove(dir.path() / "data" / "transforms_val.json");
  const train::TrainResult r = train::trainDeform(tinyOptions(dir.path() / "data", dir.path() / "b", 20));
  const train::DeformModel m = train::loadDeformModel((dir.path() / "b").string());
  const dataset::Split trainSplit = dataset::readSplit((dir.path() / "data").string(), "train");
  EXPECT_NEAR(train::evaluate(m, trainSplit, Vec3f::Zero()).psnr, r.valPsnr, 1e-3) << "scored on train";
}

TEST(DeformTrainer, BrokenModelsAreNamed) {
  test::TempDir dir;
  auto error = [](const fs::path& p) {
    try {
      train::loadDeformModel(p.string());
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error(dir.path() / "nothing").find("model.json: missing"), std::string::npos);
  fs::create_directories(dir.path() / "m");
  std::ofstream(dir.path() / "m" / "model.json") << "{\"format\": 1";
  EXPECT_NE(error(dir.path() / "m").find("bad JSON"), std::string::npos);
  std::ofstream(dir.path() / "m" / "model.json") << "{\"format\": 1, \"iteration\": 3}";
  EXPECT_NE(error(dir.path() / "m").find("missing or bad field"), std::string::npos);
  const std::string profile = R"("name": "fast", "iterations": 10, "warmup": 1, "sh_degree": 0, "sh_increase_interval": 5,
      "network": {"layers": 2, "width": 8, "position_bands": 2, "time_bands": 2})";
  std::ofstream(dir.path() / "m" / "model.json")
      << R"({"format": 1, "iteration": 3, "profile": {"low_pass": -1, )" << profile << "}}";
  EXPECT_NE(error(dir.path() / "m").find("low_pass must be"), std::string::npos);
  std::ofstream(dir.path() / "m" / "model.json") << R"({"format": 1, "iteration": 3, "profile": {)" << profile << "}}";
  std::ofstream(dir.path() / "m" / "gaussians.pt") << "not a tensor archive";
  EXPECT_NE(error(dir.path() / "m").find("cannot read the saved tensors"), std::string::npos);
}

TEST(DeformTrainer, MinimumPassesLengthenTheRunAndItsModelSaysSo) {
  test::TempDir dir;
  writeTinyDataset(dir.path() / "data");
  const fs::path out = dir.path() / "run";
  train::TrainOptions o = tinyOptions(dir.path() / "data", out, 30);
  o.profile.minPasses = 5;  // 12 views: 60 iterations, not 30
  const train::TrainResult r = train::trainDeform(o);
  EXPECT_EQ(r.iterations, 60);
  EXPECT_EQ(r.planned, 60);
  const train::DeformModel m = train::loadDeformModel(out.string());
  EXPECT_EQ(m.iteration, 60);
  EXPECT_EQ(m.profile.iterations, 60);
}

TEST(DeformTrainer, ItsFolderIsADeformationSource) {
  test::TempDir dir;
  writeTinyDataset(dir.path() / "data");
  const fs::path out = dir.path() / "run";
  train::trainDeform(tinyOptions(dir.path() / "data", out, 60));
  const train::DeformModel m = train::loadDeformModel(out.string());
  const auto source = train::openLearnedSource(out.string());
  EXPECT_NE(source->description().find("iteration 60"), std::string::npos) << source->description();
  const GaussianCloud canonical = source->canonical();
  ASSERT_EQ(canonical.size(), m.gaussians.size());
  const torch::Tensor means = m.gaussians.means.contiguous();
  for (size_t i = 0; i < canonical.size(); i += 101)
    for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(canonical.position(i)[c], means[i][c].item<float>());
  const GaussianCloud moved = m.cloudAt(0.7);
  const train::DeformedState s = source->at(0.7);
  double shift = 0;
  for (size_t i = 0; i < moved.size(); ++i) {
    EXPECT_EQ(s.positions[i], moved.position(i));
    shift += (s.positions[i] - canonical.position(i)).norm();
  }
  EXPECT_GT(shift, 0) << "past the warm-up the network moves the Gaussians";
}
