// mhg-train and mhg-eval as users run them, on the real D-NeRF Lego data: a short training
// run that already beats the random start, scored and rendered by mhg-eval.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "../support/data_dir.h"
#include "../support/server_process.h"
#include "../support/temp_dir.h"
#include "mhg/dataset/dnerf.h"
#include "mhg/imaging/png.h"
#include "mhg/scene/ply.h"

namespace fs = std::filesystem;
using namespace mhg;

namespace {

const fs::path kLego = test::dataDir() / "dnerf_lego_100";
const fs::path kJumpingJacks = test::dataDir() / "dnerf_jumpingjacks_200";

// A small robot-arm dataset made by mhg-synth in `dir`: 12 train, 2 val, 1 test views of 32x32.
std::string synthArm(const test::TempDir& dir) {
  const std::string data = (dir.path() / "arm").string();
  const test::ProcessResult r =
      test::run({MHG_SYNTH_BIN, "--scene", "robot_arm", "--gaussians", "3000", "--width", "32", "--height", "32",
                 "--train", "12", "--val", "2", "--test", "1", "--out", data},
                120);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return data;
}

const char* const kArmBox = "--init-box=-1,-1,-0.2,1,1,1.8";

}  // namespace

TEST(TrainTools, ShortLegoRunIsScoredAndRendered) {
  if (!fs::exists(kLego)) GTEST_SKIP() << kLego << " is not there";
  test::TempDir dir;
  const std::string out = (dir.path() / "lego").string();
  // --resume on a fresh folder starts from scratch and says so (scripts can always pass it).
  const test::ProcessResult t = test::run(
      {MHG_TRAIN_BIN, "--data", kLego.string(), "--out", out, "--iterations", "300", "--threads", "2", "--resume"},
      600);
  ASSERT_EQ(t.exitCode, 0) << t.err;
  EXPECT_NE(t.err.find("nothing to resume in " + out + "/deform"), std::string::npos) << t.err;
  EXPECT_NE(t.out.find("deform: 300 iterations"), std::string::npos) << t.out;
  EXPECT_NE(t.err.find("300/300"), std::string::npos) << "progress is shown";
  EXPECT_TRUE(fs::exists(fs::path(out) / "deform" / "curve.png"));

  const std::string renders = (dir.path() / "renders").string();
  const test::ProcessResult e = test::run(
      {MHG_EVAL_BIN, "--model", out, "--data", kLego.string(), "--split", "val", "--json", "--render-out", renders},
      300);
  ASSERT_EQ(e.exitCode, 0) << e.err;
  const nlohmann::json j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["split"], "val");
  EXPECT_EQ(j["views"], 11);
  EXPECT_GT(j["psnr"].get<double>(), 16.0) << "a random start scores about 10 dB";
  EXPECT_GT(j["ssim"].get<double>(), 0.6);
  EXPECT_EQ(j["per_view"].size(), 11u);
  EXPECT_DOUBLE_EQ(j["low_pass"].get<double>(), 0.02) << "scored with the fast profile's low-pass";
  EXPECT_TRUE(fs::exists(fs::path(renders) / "r_000.png"));
  // Six views in columns; ground truth, prediction and error in rows, 2-pixel gaps between.
  const Image strip = readPng((fs::path(renders) / "side_by_side.png").string());
  EXPECT_EQ(strip.width, 6 * 100 + 5 * 2);
  EXPECT_EQ(strip.height, 3 * 100 + 2 * 2);
  Vec3f heat = Vec3f::Zero();  // the error row is red where the model is wrong, never blue
  for (int y = 204; y < 304; ++y)
    for (int x = 0; x < 100; ++x) heat += strip.pixel(x, y);
  EXPECT_GT(heat.x(), 10.f);
  EXPECT_EQ(heat.z(), 0.f);
}

// The second scene (a person: articulated, non-rigid motion, 200 training views), at half its
// size so it fits CI: scored on test, which is consistent with train on this scene.
TEST(TrainTools, ShortJumpingJacksRunBeatsAnEmptyImage) {
  if (!fs::exists(kJumpingJacks)) GTEST_SKIP() << kJumpingJacks << " is not there";
  test::TempDir dir;
  const std::string out = (dir.path() / "jj").string();
  const test::ProcessResult t = test::run({MHG_TRAIN_BIN, "--data", kJumpingJacks.string(), "--out", out,
                                           "--iterations", "600", "--threads", "2", "--downscale", "2"},
                                          600);
  ASSERT_EQ(t.exitCode, 0) << t.err;
  const test::ProcessResult e = test::run({MHG_EVAL_BIN, "--model", out, "--split", "test", "--json"}, 300);
  ASSERT_EQ(e.exitCode, 0) << e.err;
  const nlohmann::json j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["views"], 20);
  EXPECT_EQ(j["downscale"], 2) << "scored at the size it was trained";

  // The person covers a small part of each frame: an all-black render already scores well,
  // so the model is measured against that.
  dataset::ReadOptions ro;
  ro.downscale = 2;
  ro.masks = false;
  const dataset::Split test = dataset::readSplit(kJumpingJacks.string(), "test", ro);
  double black = 0;
  for (const dataset::View& v : test.views) {
    Image empty = v.image;
    std::fill(empty.color.begin(), empty.color.end(), 0.0f);
    black += psnr(empty, v.image) / test.views.size();
  }
  EXPECT_GT(j["psnr"].get<double>(), black + 3.0) << "an empty image scores " << black << " dB";
  EXPECT_GT(j["ssim"].get<double>(), 0.8);
  // The silhouette band: a few percent of the pixels, part of the error, and off it the render
  // is at least as close as over the whole image.
  EXPECT_GT(j["silhouette_pixels"].get<double>(), 0.01);
  EXPECT_LT(j["silhouette_pixels"].get<double>(), 0.2);
  EXPECT_GT(j["silhouette_error_share"].get<double>(), 0.05);
  EXPECT_LT(j["silhouette_error_share"].get<double>(), 0.95);
  EXPECT_GE(j["psnr_off_silhouette"].get<double>(), j["psnr"].get<double>());
}

TEST(TrainTools, CtrlCSavesACheckpointThatResumes) {
  test::TempDir dir;
  const std::string data = synthArm(dir), out = (dir.path() / "run").string();
  const std::vector<std::string> train = {MHG_TRAIN_BIN,  "--data", data,        "--out", out,
                                          "--iterations", "100000", "--threads", "1",     kArmBox};
  test::ChildProcess p(train);
  // Interrupted once it has logged a few windows of iterations.
  const fs::path log = fs::path(out) / "deform" / "log.csv";
  for (int waited = 0; waited < 600; ++waited) {
    std::ifstream in(log);
    if (std::count(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>(), '\n') > 3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const test::ProcessResult r = p.stop(SIGINT, 60);
  EXPECT_EQ(r.exitCode, 130) << r.err;
  int stoppedAt = 0;
  const size_t at = r.err.find("interrupted at iteration ");
  ASSERT_NE(at, std::string::npos) << r.err;
  std::sscanf(r.err.c_str() + at, "interrupted at iteration %d", &stoppedAt);
  EXPECT_GE(stoppedAt, 30);
  EXPECT_NE(r.err.find("--resume continues"), std::string::npos) << r.err;
  const nlohmann::json model = nlohmann::json::parse(std::ifstream(fs::path(out) / "deform" / "model.json"));
  EXPECT_EQ(model["iteration"], stoppedAt) << "the checkpoint is of the iteration it stopped at";

  std::vector<std::string> resume = train;
  resume.insert(resume.end(), {"--resume"});
  resume[6] = std::to_string(stoppedAt + 20);  // --iterations: a little further
  const test::ProcessResult more = test::run(resume, 120);
  EXPECT_EQ(more.exitCode, 0) << more.err;
  EXPECT_NE(more.err.find("resuming " + out + "/deform at iteration " + std::to_string(stoppedAt)), std::string::npos)
      << more.err;
}

TEST(TrainTools, EvalRendersAnOrbitOfNewViews) {
  test::TempDir dir;
  const std::string data = synthArm(dir), out = (dir.path() / "run").string(), renders = (dir.path() / "r").string();
  ASSERT_EQ(test::run({MHG_TRAIN_BIN, "--data", data, "--out", out, "--iterations", "150", kArmBox}, 120).exitCode, 0);
  const test::ProcessResult e =
      test::run({MHG_EVAL_BIN, "--model", out, "--data", data, "--render-out", renders, "--orbit", "12"}, 120);
  ASSERT_EQ(e.exitCode, 0) << e.err;
  EXPECT_NE(e.err.find("orbit [############################] 12/12"), std::string::npos) << e.err;
  std::vector<Image> frames;
  for (const char* name : {"orbit_000.png", "orbit_001.png", "orbit_011.png"}) {
    ASSERT_TRUE(fs::exists(fs::path(renders) / name)) << name;
    frames.push_back(readPng((fs::path(renders) / name).string()));
    EXPECT_EQ(frames.back().width, 32);
  }
  double lit = 0, moved = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      lit += frames[0].pixel(x, y).sum();
      moved += (frames[0].pixel(x, y) - frames[1].pixel(x, y)).cwiseAbs().sum();
    }
  EXPECT_GT(lit, 10.0) << "the arm is in view";
  EXPECT_GT(moved, 1.0) << "the camera moves between frames";
  const Image sheet = readPng((fs::path(renders) / "orbit_sheet.png").string());
  EXPECT_EQ(sheet.width, 8 * 32 + 7 * 2);
  EXPECT_EQ(sheet.height, 32);

  const test::ProcessResult bad = test::run({MHG_EVAL_BIN, "--model", out, "--data", data, "--orbit", "12"}, 60);
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.err.find("--orbit needs --render-out"), std::string::npos) << bad.err;

  // The Gaussians at a time as a PLY any 3DGS viewer reads: the canonical ones, moved.
  const std::string ply = (dir.path() / "t.ply").string();
  const test::ProcessResult x =
      test::run({MHG_EVAL_BIN, "--model", out, "--data", data, "--export-ply", ply, "--at-time", "0.7"}, 60);
  ASSERT_EQ(x.exitCode, 0) << x.err;
  const GaussianCloud atTime = readPly(ply), canonical = readPly((fs::path(out) / "deform" / "gaussians.ply").string());
  ASSERT_EQ(atTime.size(), canonical.size());
  EXPECT_EQ(atTime.opacity, canonical.opacity);
  double shift = 0;
  for (size_t i = 0; i < atTime.positions.size(); ++i) shift += std::abs(atTime.positions[i] - canonical.positions[i]);
  EXPECT_GT(shift / atTime.size(), 1e-4) << "the deformation moved them";
  for (size_t i = 0; i < atTime.size(); ++i) {
    const float* q = &atTime.rotations[4 * i];
    ASSERT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.f, 1e-4f) << "unit quaternions";
  }
  const test::ProcessResult late =
      test::run({MHG_EVAL_BIN, "--model", out, "--data", data, "--export-ply", ply, "--at-time", "1.5"}, 60);
  EXPECT_NE(late.exitCode, 0);
  EXPECT_NE(late.err.find("--at-time"), std::string::npos) << late.err;
}

// --parts-ceiling: the true parts voted onto the deform stage's Gaussians and scored as it moves
// them (mhg-synth data, which has the true parts); refused without them, and for a bundle.
TEST(TrainTools, EvalScoresTheDeformStagesPartsCeiling) {
  test::TempDir dir;
  const std::string data = synthArm(dir), out = (dir.path() / "run").string();
  ASSERT_EQ(test::run({MHG_TRAIN_BIN, "--data", data, "--out", out, "--iterations", "150", kArmBox}, 120).exitCode, 0);
  const test::ProcessResult e =
      test::run({MHG_EVAL_BIN, "--model", out, "--data", data, "--split", "test", "--parts-ceiling", "--json"}, 120);
  ASSERT_EQ(e.exitCode, 0) << e.err;
  const nlohmann::json j = nlohmann::json::parse(e.out);
  ASSERT_TRUE(j.contains("parts_ceiling")) << e.out;
  const double miou = j["parts_ceiling"]["miou"].get<double>();
  EXPECT_GT(miou, 0.0);
  EXPECT_LE(miou, 1.0);
  EXPECT_EQ(j["parts_ceiling"]["parts"].size(), 7u) << "the arm's seven true parts";

  const std::string bare = (dir.path() / "bare").string();
  fs::copy(data, bare, fs::copy_options::recursive);
  fs::remove_all(fs::path(bare) / "gt" / "parts");
  const test::ProcessResult none =
      test::run({MHG_EVAL_BIN, "--model", out, "--data", bare, "--split", "test", "--parts-ceiling"}, 60);
  EXPECT_EQ(none.exitCode, 2);
  EXPECT_NE(none.err.find("--parts-ceiling needs the true parts"), std::string::npos) << none.err;
  const test::ProcessResult bundle = test::run({MHG_EVAL_BIN, "--bundle", dir.path().string(), "--parts-ceiling"}, 60);
  EXPECT_EQ(bundle.exitCode, 2);
  EXPECT_NE(bundle.err.find("--parts-ceiling are for --model"), std::string::npos) << bundle.err;
}

TEST(TrainTools, ThePaperProfileTrainsAndScores) {
  // DGS's 8x256 network with its skip, 10 and 6 encoding bands and 0.3 px^2 low-pass, on few
  // Gaussians so that a CPU runs it in seconds.
  test::TempDir dir;
  const std::string data = synthArm(dir), out = (dir.path() / "run").string();
  const test::ProcessResult t =
      test::run({MHG_TRAIN_BIN, "--data", data, "--out", out, "--profile", "paper", "--iterations", "60", "--set",
                 "initial_gaussians=2000", "--max-gaussians", "5000", kArmBox},
                300);
  ASSERT_EQ(t.exitCode, 0) << t.err;
  const nlohmann::json model = nlohmann::json::parse(std::ifstream(fs::path(out) / "deform" / "model.json"));
  EXPECT_EQ(model["profile"]["name"], "paper");
  EXPECT_EQ(model["profile"]["network"]["layers"], 8);
  EXPECT_EQ(model["profile"]["network"]["width"], 256);
  const test::ProcessResult e = test::run({MHG_EVAL_BIN, "--model", out, "--data", data, "--json"}, 120);
  ASSERT_EQ(e.exitCode, 0) << e.err;
  const nlohmann::json j = nlohmann::json::parse(e.out);
  EXPECT_DOUBLE_EQ(j["low_pass"].get<double>(), 0.3);
  EXPECT_GT(j["psnr"].get<double>(), 12.0) << "past a black image";
}

TEST(TrainTools, EvalScoresAModelAsItWasTrained) {
  // Trained over white at half size: mhg-eval's defaults are the model's dataset and options.
  test::TempDir dir;
  const std::string data = synthArm(dir), out = (dir.path() / "run").string();
  const test::ProcessResult t = test::run({MHG_TRAIN_BIN, "--data", data, "--out", out, "--iterations", "60",
                                           "--background", "1,1,1", "--downscale", "2", kArmBox},
                                          120);
  ASSERT_EQ(t.exitCode, 0) << t.err;
  double trained = 0;
  const size_t at = t.out.find("val PSNR ");
  ASSERT_NE(at, std::string::npos) << t.out;
  std::sscanf(t.out.c_str() + at, "val PSNR %lf", &trained);

  // Training again into it without --resume would lose the model: refused, unless asked.
  const std::vector<std::string> again = {MHG_TRAIN_BIN, "--data",       data,    "--out",       out, "--iterations",
                                          "20",          "--background", "1,1,1", "--downscale", "2", kArmBox};
  const test::ProcessResult refused = test::run(again, 60);
  EXPECT_EQ(refused.exitCode, 2);
  EXPECT_NE(refused.err.find("already holds a model (iteration 60): --resume continues it, --overwrite starts over"),
            std::string::npos)
      << refused.err;

  const test::ProcessResult e = test::run({MHG_EVAL_BIN, "--model", out, "--json"}, 60);
  ASSERT_EQ(e.exitCode, 0) << e.err;
  EXPECT_NE(e.err.find("val [############################] 2/2"), std::string::npos) << "progress on stderr: " << e.err;
  const nlohmann::json j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["data"], fs::absolute(data).string());
  EXPECT_EQ(j["background"], nlohmann::json::array({1.0, 1.0, 1.0}));
  EXPECT_EQ(j["downscale"], 2);
  EXPECT_NEAR(j["psnr"].get<double>(), trained, 0.006) << "the score the trainer reported";
  const test::ProcessResult black = test::run({MHG_EVAL_BIN, "--model", out, "--background", "0,0,0", "--json"}, 60);
  ASSERT_EQ(black.exitCode, 0) << black.err;
  EXPECT_EQ(nlohmann::json::parse(black.out)["background"], nlohmann::json::array({0.0, 0.0, 0.0})) << "a flag wins";

  std::vector<std::string> over = again;
  over.push_back("--overwrite");
  const test::ProcessResult overwritten = test::run(over, 60);
  EXPECT_EQ(overwritten.exitCode, 0) << overwritten.err;
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(fs::path(out) / "deform" / "model.json"))["iteration"], 20);

  fs::rename(data, data + "_moved");
  const test::ProcessResult gone = test::run({MHG_EVAL_BIN, "--model", out}, 60);
  EXPECT_EQ(gone.exitCode, 2);
  EXPECT_NE(gone.err.find("give --data"), std::string::npos) << gone.err;
}

TEST(TrainTools, BadArgumentsAreRefused) {
  test::TempDir dir;
  test::ProcessResult r = test::run(
      {MHG_TRAIN_BIN, "--data", dir.path().string(), "--out", (dir.path() / "o").string(), "--stages", "deform,fly"},
      30);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("unknown stage 'fly'"), std::string::npos) << r.err;
  r = test::run({MHG_TRAIN_BIN, "--data", dir.path().string(), "--out", (dir.path() / "o").string()}, 30);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("transforms_train.json: missing"), std::string::npos) << r.err;
  r = test::run(
      {MHG_TRAIN_BIN, "--data", dir.path().string(), "--out", (dir.path() / "o").string(), "--background", "1,2,3"},
      30);
  EXPECT_EQ(r.exitCode, 2);
  r = test::run({MHG_EVAL_BIN, "--model", (dir.path() / "none").string(), "--data", dir.path().string()}, 30);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("model.json: missing"), std::string::npos) << r.err;
  const std::vector<std::string> base{MHG_TRAIN_BIN, "--data", dir.path().string(), "--out",
                                      (dir.path() / "o").string()};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return test::run(args, 30);
  };
  for (auto [set, message] : {std::pair<const char*, const char*>{
                                  "warmp=10", "unknown profile field 'warmp' (one of iterations, min_passes, warmup,"},
                              {"lr_deform=fast", "'fast' is not a valid value for lr_deform"},
                              {"sh_degree=4", "sh_degree must be 0 to 3"},
                              {"warmup", "is not name=value"}}) {
    r = with({"--set", set});
    EXPECT_EQ(r.exitCode, 2) << set;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir.path() / "o")) << "nothing is written for a refused command";
}

TEST(TrainTools, ADgsCheckpointIsImportedScoredAndBuiltOn) {
  test::TempDir dir;
  const std::string data = synthArm(dir), out = (dir.path() / "out").string();
  const std::string dgs = (fs::path(MHG_FIXTURES_DIR) / "dgs").string();
  const test::ProcessResult i =
      test::run({MHG_TRAIN_BIN, "--data", data, "--out", out, "--import-dgs", dgs + "/blender", "--threads", "2"}, 120);
  ASSERT_EQ(i.exitCode, 0) << i.err;
  EXPECT_NE(i.out.find("deform: imported DGS iteration 7000: 48 Gaussians, SH degree 3, network 8 x 64 with a time "
                       "network 256 -> 30"),
            std::string::npos)
      << i.out;
  EXPECT_NE(i.err.find("white background"), std::string::npos) << "cfg_args' background differs from --background";
  const nlohmann::json model = nlohmann::json::parse(std::ifstream(fs::path(out) / "deform" / "model.json"));
  EXPECT_NE(model["imported"].get<std::string>().find("iteration 7000"), std::string::npos);

  const test::ProcessResult e = test::run({MHG_EVAL_BIN, "--model", out, "--split", "val", "--json"}, 120);
  ASSERT_EQ(e.exitCode, 0) << e.err;
  const nlohmann::json j = nlohmann::json::parse(e.out);
  EXPECT_GT(j["psnr"].get<double>(), 0);
  EXPECT_LT(j["psnr"].get<double>(), 100);

  // --resume keeps the import and the hierarchy stages build on it.
  const test::ProcessResult h = test::run({MHG_TRAIN_BIN, "--data", data, "--out", out, "--import-dgs",
                                           dgs + "/blender", "--stages", "deform,init", "--resume", "--threads", "2"},
                                          300);
  ASSERT_EQ(h.exitCode, 0) << h.err;
  EXPECT_NE(h.out.find("deform: kept the import of DGS iteration 7000"), std::string::npos) << h.out;
  EXPECT_TRUE(fs::exists(fs::path(out) / "bundle" / "bundle.json"));

  const test::ProcessResult six = test::run(
      {MHG_TRAIN_BIN, "--data", data, "--out", (dir.path() / "six").string(), "--import-dgs", dgs + "/six_dof"}, 60);
  EXPECT_EQ(six.exitCode, 1);
  EXPECT_NE(six.err.find("six_dof/deform/iteration_100/deform.pth: is a 6-DoF network"), std::string::npos) << six.err;
  const test::ProcessResult stages = test::run(
      {MHG_TRAIN_BIN, "--data", data, "--out", out, "--import-dgs", dgs + "/blender", "--stages", "init"}, 60);
  EXPECT_EQ(stages.exitCode, 2);
  EXPECT_NE(stages.err.find("--import-dgs is the deform stage"), std::string::npos) << stages.err;
}

TEST(TrainTools, ShowProfileListsTheOverriddenFields) {
  test::TempDir dir;
  const test::ProcessResult r =
      test::run({MHG_TRAIN_BIN, "--data", dir.path().string(), "--out", (dir.path() / "o").string(), "--profile",
                 "paper", "--set", "warmup=1234", "--set", "lr_deform=0.0005", "--show-profile"},
                30);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("profile paper"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  warmup=1234\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  lr_deform=0.0005\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  network_width=256\n"), std::string::npos) << "paper keeps DGS's width: " << r.out;
  EXPECT_FALSE(fs::exists(dir.path() / "o"));
}
