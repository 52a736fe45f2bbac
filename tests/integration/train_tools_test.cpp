// mhg-train and mhg-eval as users run them, on the real D-NeRF Lego data: a short training
// run that already beats the random start, scored and rendered by mhg-eval.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "../support/server_process.h"
#include "../support/data_dir.h"
#include "../support/temp_dir.h"

namespace fs = std::filesystem;
using namespace mhg;

namespace {
const fs::path kLego = test::dataDir() / "dnerf_lego_100";
}

TEST(TrainTools, ShortLegoRunIsScoredAndRendered) {
  if (!fs::exists(kLego)) GTEST_SKIP() << kLego << " is not there";
  test::TempDir dir;
  const std::string out = (dir.path() / "lego").string();
  const test::ProcessResult t =
      test::run({MHG_TRAIN_BIN, "--data", kLego.string(), "--out", out, "--iterations", "300", "--threads", "2"}, 600);
  ASSERT_EQ(t.exitCode, 0) << t.err;
  EXPECT_NE(t.out.find("deform: 300 iterations"), std::string::npos) << t.out;
  EXPECT_NE(t.err.find("300/300"), std::string::npos) << "progress is shown";
  EXPECT_TRUE(fs::exists(fs::path(out) / "deform" / "curve.png"));

  const std::string renders = (dir.path() / "renders").string();
  const test::ProcessResult e = test::run(
      {MHG_EVAL_BIN, "--model", out, "--data", kLego.string(), "--split", "val", "--json", "--render-out", renders}, 300);
  ASSERT_EQ(e.exitCode, 0) << e.err;
  const nlohmann::json j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["split"], "val");
  EXPECT_EQ(j["views"], 11);
  EXPECT_GT(j["psnr"].get<double>(), 16.0) << "a random start scores about 10 dB";
  EXPECT_GT(j["ssim"].get<double>(), 0.6);
  EXPECT_EQ(j["per_view"].size(), 11u);
  EXPECT_TRUE(fs::exists(fs::path(renders) / "r_000.png"));
  EXPECT_TRUE(fs::exists(fs::path(renders) / "side_by_side.png"));
}

TEST(TrainTools, BadArgumentsAreRefused) {
  test::TempDir dir;
  test::ProcessResult r = test::run({MHG_TRAIN_BIN, "--data", dir.path().string(), "--out", (dir.path() / "o").string(),
                                     "--stages", "deform,fly"}, 30);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("unknown stage 'fly'"), std::string::npos) << r.err;
  r = test::run({MHG_TRAIN_BIN, "--data", dir.path().string(), "--out", (dir.path() / "o").string()}, 30);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("transforms_train.json: missing"), std::string::npos) << r.err;
  r = test::run({MHG_TRAIN_BIN, "--data", dir.path().string(), "--out", (dir.path() / "o").string(), "--background", "1,2,3"}, 30);
  EXPECT_EQ(r.exitCode, 2);
  r = test::run({MHG_EVAL_BIN, "--model", (dir.path() / "none").string(), "--data", dir.path().string()}, 30);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("model.json: missing"), std::string::npos) << r.err;
}
