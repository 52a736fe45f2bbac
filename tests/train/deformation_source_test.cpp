// The ground-truth deformation source against the scene mhg-synth rendered (at its sampled
// times and between them), and every way its files can be wrong.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../support/server_process.h"
#include "../support/temp_dir.h"
#include "mhg/scene/format_error.h"
#include "mhg/synth/scenes.h"
#include "mhg/train/deformation_source.h"

namespace fs = std::filesystem;
using namespace mhg;

namespace {

// robot_arm, seed 2, 2000 Gaussians, trajectories at 11 times (0, 0.1, ... 1).
std::string synthArm(const test::TempDir& dir) {
  const std::string data = (dir.path() / "arm").string();
  const test::ProcessResult r =
      test::run({MHG_SYNTH_BIN, "--scene", "robot_arm", "--seed", "2", "--gaussians", "2000", "--width", "24",
                 "--height", "24", "--train", "3", "--val", "1", "--test", "1", "--trajectory-steps", "11", "--out", data},
                120);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return data;
}

synth::SynthScene arm() {
  synth::SynthOptions o;
  o.seed = 2;
  o.gaussians = 2000;
  return synth::makeScene("robot_arm", o);
}

std::string errorOf(const std::string& data) {
  try {
    train::openGroundTruthSource(data);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(GroundTruthSource, FollowsTheSceneAtAndBetweenItsTimes) {
  test::TempDir dir;
  const std::string data = synthArm(dir);
  const auto source = train::openGroundTruthSource(data);
  const synth::SynthScene scene = arm();
  ASSERT_EQ(source->canonical().size(), scene.cloud.size());
  EXPECT_NE(source->description().find("11 times"), std::string::npos) << source->description();

  const train::DeformedState at = source->at(0.3);  // a sampled time: exact
  const GaussianCloud posed = scene.posedCloud(0.3);
  ASSERT_EQ(at.positions.size(), posed.size());
  for (size_t i = 0; i < posed.size(); i += 37) {
    EXPECT_LT((at.positions[i] - posed.position(i)).norm(), 1e-6f) << i;
    const float* r = &posed.rotations[4 * i];
    EXPECT_GT(std::abs(at.rotations[i].dot(Quatf(r[0], r[1], r[2], r[3]).normalized())), 1 - 1e-6f) << i;
  }
  // Halfway between samples: the samples' midpoint and their rotations' halfway turn, off
  // the true path by less than half a step (a chord's sag on a turning arm).
  const train::DeformedState mid = source->at(0.35);
  const GaussianCloud truth = scene.posedCloud(0.35), next = scene.posedCloud(0.4);
  double worst = 0, step = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    EXPECT_LT((mid.positions[i] - 0.5f * (posed.position(i) + next.position(i))).norm(), 1e-5f) << i;
    const float* a = &posed.rotations[4 * i];
    const float* b = &next.rotations[4 * i];
    const Quatf half = Quatf(a[0], a[1], a[2], a[3]).normalized().slerp(0.5f, Quatf(b[0], b[1], b[2], b[3]).normalized());
    EXPECT_GT(std::abs(mid.rotations[i].dot(half)), 1 - 1e-5f) << i;
    worst = std::max(worst, double((mid.positions[i] - truth.position(i)).norm()));
    step = std::max(step, double((next.position(i) - posed.position(i)).norm()));
  }
  EXPECT_LT(worst, 0.5 * step);
  EXPECT_GT(worst, 0.0) << "the arm moves between samples";
  // Outside [0, 1] it holds the ends.
  EXPECT_EQ(source->at(-1).positions[5], source->at(0).positions[5]);
}

TEST(GroundTruthSource, BadFilesAreNamedWithTheirProblem) {
  test::TempDir dir;
  EXPECT_NE(errorOf((dir.path() / "nothing").string()).find("mhg-synth"), std::string::npos);
  const std::string data = synthArm(dir);
  const fs::path json = fs::path(data) / "gt" / "trajectories.json", f32 = fs::path(data) / "gt" / "trajectories.f32";
  const nlohmann::json good = nlohmann::json::parse(std::ifstream(json));

  fs::resize_file(f32, fs::file_size(f32) - 28);  // the last Gaussian of the last time cut off
  std::string e = errorOf(data);
  EXPECT_NE(e.find("trajectories.f32"), std::string::npos) << e;
  EXPECT_NE(e.find("11 times of 2000 Gaussians"), std::string::npos) << e;

  nlohmann::json old = good;
  old.erase("channels");  // positions only, as mhg-synth wrote them before rotations
  std::ofstream(json) << old.dump();
  e = errorOf(data);
  EXPECT_NE(e.find("trajectories.json"), std::string::npos) << e;
  EXPECT_NE(e.find("channels"), std::string::npos) << e;

  nlohmann::json fewer = good;
  fewer["gaussians"] = 1999;
  std::ofstream(json) << fewer.dump();
  EXPECT_NE(errorOf(data).find("not 2000"), std::string::npos) << errorOf(data);

  nlohmann::json backwards = good;
  backwards["times"][3] = 0.05;
  std::ofstream(json) << backwards.dump();
  EXPECT_NE(errorOf(data).find("increasing"), std::string::npos) << errorOf(data);

  std::ofstream(json) << "{not json";
  EXPECT_NE(errorOf(data).find("JSON"), std::string::npos) << errorOf(data);
}
