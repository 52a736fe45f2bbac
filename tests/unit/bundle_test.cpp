#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../support/temp_dir.h"
#include "mhg/bundle/model_bundle.h"
#include "mhg/scene/format_error.h"
#include "mhg/scene/ply.h"
#include "mhg/synth/scenes.h"

using namespace mhg;
namespace fs = std::filesystem;

namespace {

ModelBundle sampleBundle() {
  ModelBundle b = synth::toBundle(synth::makeScene("pendulum", {5, 1500, 2}));
  b.provenance = R"({"source":"test"})";
  return b;
}

nlohmann::json readJson(const std::string& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}
void writeJson(const std::string& p, const nlohmann::json& j) {
  std::ofstream out(p);
  out << j.dump(1);
}

void expectRejected(const std::string& dir, const std::string& needle, const std::string& file = kBundleJson) {
  try {
    readBundle(dir);
    FAIL() << "accepted a bad bundle, expected '" << needle << "'";
  } catch (const FormatError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
  }
}

}  // namespace

TEST(Bundle, RoundTrip) {
  test::TempDir dir;
  const ModelBundle b = sampleBundle();
  writeBundle(dir.file("m"), b);
  const ModelBundle r = readBundle(dir.file("m"));
  EXPECT_EQ(r.sceneName, b.sceneName);
  EXPECT_DOUBLE_EQ(r.duration, b.duration);
  EXPECT_EQ(r.tree.size(), b.tree.size());
  for (int n = 0; n < b.tree.size(); ++n) {
    const MotionNode &x = b.tree.node(n), &y = r.tree.node(n);
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.edge, y.edge);
    EXPECT_EQ(x.layer, y.layer);
    EXPECT_EQ(x.gaussians, y.gaussians);
    EXPECT_EQ(x.canonicalCenter, y.canonicalCenter);
    EXPECT_EQ(x.anchor, y.anchor);
    EXPECT_EQ(x.color, y.color);
  }
  EXPECT_EQ(r.cloud.positions, b.cloud.positions);
  EXPECT_EQ(r.cloud.nodeIds, b.cloud.nodeIds);
  EXPECT_EQ(r.cloud.shDegree, 2);
  EXPECT_EQ(r.normalization.center, b.normalization.center);
  EXPECT_NE(r.provenance.find("test"), std::string::npos);
}

TEST(Bundle, RejectsCorruptMetadata) {
  test::TempDir dir;
  const std::string m = dir.file("m");
  writeBundle(m, sampleBundle());
  const std::string jp = m + "/" + kBundleJson;
  const nlohmann::json good = readJson(jp);

  auto edit = [&](auto change, const std::string& needle) {
    nlohmann::json j = good;
    change(j);
    writeJson(jp, j);
    expectRejected(m, needle);
  };
  edit([](auto& j) { j["version"] = 7; }, "format version 7");
  edit([](auto& j) { j.erase("nodes"); }, "missing field bundle.nodes");
  edit([](auto& j) { j["nodes"][1]["edge"] = "bogus"; }, "nodes[1].edge");
  edit([](auto& j) { j["nodes"][2]["parent"] = 40; }, "out of range");
  edit([](auto& j) { j["nodes"][1]["gaussians"] = 3; }, "claims 3 Gaussians");
  edit([](auto& j) { j["gaussians"]["count"] = 12; }, "gaussians.count is 12");
  edit([](auto& j) { j["scene"]["duration_s"] = "long"; }, "duration_s must be a number");
  edit([](auto& j) { j["gaussians"]["file"] = "../../etc/passwd"; }, "inside the bundle");
  edit([](auto& j) { j["networks"]["width"] = 0; }, "width");
  {
    std::ofstream out(jp);
    out << "{ \"format\": \"mhg-bundle\", ";
  }
  expectRejected(m, "invalid JSON");
}

TEST(Bundle, RejectsCorruptGaussians) {
  test::TempDir dir;
  const std::string m = dir.file("m");
  ModelBundle b = sampleBundle();
  writeBundle(m, b);
  // A Gaussian that points to a node that does not exist.
  GaussianCloud c = b.cloud;
  c.nodeIds[0] = 99;
  writePly(m + "/" + kBundleGaussians, c);
  expectRejected(m, "node 99, which does not exist");
  // Truncated PLY: the error names the PLY file.
  writePly(m + "/" + kBundleGaussians, b.cloud);
  fs::resize_file(m + "/" + kBundleGaussians, fs::file_size(m + "/" + kBundleGaussians) / 2);
  expectRejected(m, "truncated", kBundleGaussians);
  expectRejected(dir.file("absent"), "not a directory", "absent");
}

TEST(Bundle, FailedWriteKeepsTheSavedBundle) {
  test::TempDir dir;
  const std::string m = dir.file("m");
  const ModelBundle good = sampleBundle();
  writeBundle(m, good);
  ModelBundle bad = good;
  bad.tree.node(1).parent = 77;
  EXPECT_THROW(writeBundle(m, bad), FormatError);
  EXPECT_EQ(readBundle(m).tree.node(1).parent, good.tree.node(1).parent);
}
