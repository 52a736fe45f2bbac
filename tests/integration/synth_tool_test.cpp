// mhg-synth as users run it: a small dataset with masks and ground truth that the dataset
// reader accepts, whose trajectories are the scene's own.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "../support/server_process.h"
#include "../support/temp_dir.h"
#include "mhg/bundle/model_bundle.h"
#include "mhg/dataset/dnerf.h"
#include "mhg/synth/scenes.h"

using namespace mhg;
namespace fs = std::filesystem;

TEST(SynthTool, WritesADatasetWithGroundTruth) {
  test::TempDir dir;
  const std::string out = (dir.path() / "arm").string();
  const test::ProcessResult r = test::run({MHG_SYNTH_BIN, "--scene", "robot_arm", "--seed", "3", "--out", out, "--width",
                                           "48", "--height", "40", "--gaussians", "2000", "--train", "4", "--val", "2",
                                           "--test", "3", "--trajectory-steps", "9"},
                                          120);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  synth::SynthOptions o;
  o.seed = 3;
  o.gaussians = 2000;
  const synth::SynthScene scene = synth::makeScene("robot_arm", o);
  const int levels = scene.tree.layerCount() - 1;

  std::map<std::string, size_t> counts{{"train", 4}, {"val", 2}, {"test", 3}};
  for (const auto& [split, n] : counts) {
    const dataset::Split s = dataset::readSplit(out, split);
    ASSERT_EQ(s.views.size(), n);
    EXPECT_EQ(s.width(), 48);
    EXPECT_EQ(s.height(), 40);
    ASSERT_EQ(s.maskLevels(), levels);
    EXPECT_DOUBLE_EQ(s.views.front().time, 0.0);
    EXPECT_DOUBLE_EQ(s.views.back().time, 1.0);
    for (const dataset::View& v : s.views) {
      std::set<int> ids(v.masks.back().begin(), v.masks.back().end());
      EXPECT_TRUE(ids.count(0)) << "background";
      EXPECT_GE(ids.size(), 3u) << "several parts in view";
      for (int id : ids) EXPECT_LE(id, scene.tree.size());
      // Coarse levels merge fine parts: never more labels than the finer level.
      std::set<int> coarse(v.masks.front().begin(), v.masks.front().end());
      EXPECT_LE(coarse.size(), ids.size());
      float alpha = 0;
      for (float a : v.image.alpha) alpha += a;
      EXPECT_GT(alpha, 50.0f) << "the arm is in view";
      EXPECT_LT(alpha, 48.0f * 40.0f - 50.0f) << "and so is the background (RGBA)";
    }
    EXPECT_TRUE(fs::exists(fs::path(out) / "gt" / "parts" / split / "1" / "r_000.png"));
  }

  const ModelBundle gt = readBundle((fs::path(out) / "gt").string());
  EXPECT_EQ(gt.cloud.size(), 2000u);
  EXPECT_EQ(gt.tree.size(), scene.tree.size());
  const nlohmann::json h = nlohmann::json::parse(std::ifstream(fs::path(out) / "gt" / "hierarchy.json"));
  EXPECT_EQ(h["levels"], levels);
  EXPECT_EQ(h["nodes"].size(), static_cast<size_t>(scene.tree.size()));

  const nlohmann::json tj = nlohmann::json::parse(std::ifstream(fs::path(out) / "gt" / "trajectories.json"));
  const size_t steps = tj["times"].size();
  EXPECT_EQ(steps, 9u) << "--trajectory-steps";
  EXPECT_EQ(tj["channels"].size(), 7u);
  std::ifstream data(fs::path(out) / "gt" / "trajectories.f32", std::ios::binary);
  std::vector<float> all(steps * 2000 * 7);
  data.read(reinterpret_cast<char*>(all.data()), static_cast<std::streamsize>(all.size() * sizeof(float)));
  ASSERT_TRUE(data);
  EXPECT_EQ(data.peek(), EOF) << "nothing after the last time";
  const size_t k = steps / 2;
  const GaussianCloud expected = scene.posedCloud(tj["times"][k].get<double>());
  for (size_t i = 0; i < 2000; i += 97) {
    const float* row = &all[(k * 2000 + i) * 7];
    EXPECT_EQ(Vec3f(row[0], row[1], row[2]), expected.position(i));
    for (int c = 0; c < 4; ++c) EXPECT_EQ(row[3 + c], expected.rotations[4 * i + c]);
  }
  // T is the deformation field's largest displacement, not a placeholder.
  EXPECT_GT(gt.ranges.translation, 0.05 * gt.ranges.position);
  EXPECT_LT(gt.ranges.translation, gt.ranges.position);
}

TEST(SynthTool, BadArgumentsAreRefused) {
  test::TempDir dir;
  test::ProcessResult r = test::run({MHG_SYNTH_BIN, "--scene", "teapot", "--out", dir.path().string()}, 30);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("unknown scene 'teapot'"), std::string::npos) << r.err;
  r = test::run({MHG_SYNTH_BIN, "--out", dir.path().string(), "--width", "5"}, 30);
  EXPECT_NE(r.exitCode, 0);
  r = test::run({MHG_SYNTH_BIN}, 30);
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
}
