// Rigid parts from the ground-truth motion of the built-in scenes, scored by mean IoU against
// the true parts (one-to-one matching), and the features are what they claim (equal along a part).
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "../support/server_process.h"
#include "../support/temp_dir.h"
#include "mhg/bundle/model_bundle.h"
#include "mhg/cluster/matching.h"
#include "mhg/train/part_tree.h"
#include "mhg/train/rigid_parts.h"

namespace fs = std::filesystem;
using namespace mhg;

namespace {

std::string synth(const test::TempDir& dir, const std::string& scene, unsigned seed) {
  const std::string data = (dir.path() / (scene + std::to_string(seed))).string();
  const test::ProcessResult r =
      test::run({MHG_SYNTH_BIN, "--scene", scene, "--seed", std::to_string(seed), "--gaussians", "3000", "--width", "16",
                 "--height", "16", "--train", "2", "--val", "1", "--test", "1", "--out", data},
                120);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return data;
}

}  // namespace

TEST(RigidParts, FeaturesAreEqualAlongARigidPart) {
  test::TempDir dir;
  const auto source = train::openGroundTruthSource(synth(dir, "robot_arm", 1));
  const std::vector<float> f = train::rigidMotionFeatures(*source, 8, 1.0);
  const std::vector<int32_t>& node = source->canonical().nodeIds;
  // Two Gaussians of link2 (rigid), far apart along it, have the same rigid motion.
  std::vector<size_t> link2;
  for (size_t i = 0; i < node.size(); ++i)
    if (node[i] == 2) link2.push_back(i);
  ASSERT_GE(link2.size(), 2u);
  const size_t a = link2.front(), b = link2.back();
  float worst = 0, apart = 0;
  for (size_t c = 0; c < 48; ++c) worst = std::max(worst, std::abs(f[a * 48 + c] - f[b * 48 + c]));
  for (size_t i = 0; i < node.size(); ++i)
    if (node[i] == 0) {
      for (size_t c = 0; c < 48; ++c) apart = std::max(apart, std::abs(f[a * 48 + c] - f[i * 48 + c]));
      break;
    }
  EXPECT_LT(worst, 1e-3f) << "float rounding only";
  EXPECT_GT(apart, 0.1f) << "the base does not move as link2 does";
}

TEST(RigidParts, TheBuiltInScenesPartsAreFound) {
  test::TempDir dir;
  for (const char* scene : {"robot_arm", "pendulum"})
  for (unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(std::string(scene) + " seed " + std::to_string(seed));
    const auto source = train::openGroundTruthSource(synth(dir, scene, seed));
    const train::RigidParts p = train::findRigidParts(*source, {});
    const std::vector<int32_t>& truth = source->canonical().nodeIds;
    std::set<int32_t> nodes(truth.begin(), truth.end());
    EXPECT_EQ(p.parts, static_cast<int>(nodes.size())) << scene;
    const cluster::PartMatch m = cluster::matchParts(p.labels, std::vector<int>(truth.begin(), truth.end()));
    EXPECT_GE(m.meanIoU, 0.99);
    for (size_t k = 0; k < m.iou.size(); ++k) EXPECT_GE(m.iou[k], 0.98) << "node " << m.truthLabels[k];
    EXPECT_GT(p.translationRange, 0) << scene;
    EXPECT_GT(p.explained, 0.9) << scene;
  }
}

TEST(PartTree, TheBuiltInScenesJointsAreFound) {
  test::TempDir dir;
  for (const char* scene : {"robot_arm", "pendulum"})
    for (unsigned seed : {1u, 2u, 3u}) {
      SCOPED_TRACE(std::string(scene) + " seed " + std::to_string(seed));
      const std::string data = synth(dir, scene, seed);
      const auto source = train::openGroundTruthSource(data);
      const train::RigidParts parts = train::findRigidParts(*source, {});
      const std::vector<int32_t>& ids = source->canonical().nodeIds;
      const cluster::PartMatch m = cluster::matchParts(parts.labels, std::vector<int>(ids.begin(), ids.end()));
      ASSERT_GE(m.meanIoU, 0.99);
      std::vector<int> nodeOfPart(static_cast<size_t>(parts.parts), -1);
      for (size_t k = 0; k < m.matched.size(); ++k) nodeOfPart[static_cast<size_t>(m.matched[k])] = m.truthLabels[k];
      const train::PartTree tree = train::buildPartTree(*source, parts.labels, parts.parts, parts.translationRange);
      const MotionTree truth = readBundle((fs::path(data) / "gt").string()).tree;
      EXPECT_EQ(nodeOfPart[static_cast<size_t>(tree.root)], 0) << "the body is the root";
      for (int p = 0; p < parts.parts; ++p) {
        if (p == tree.root) continue;
        const MotionNode& n = truth.node(nodeOfPart[static_cast<size_t>(p)]);
        EXPECT_EQ(nodeOfPart[static_cast<size_t>(tree.parent[static_cast<size_t>(p)])], n.parent) << n.name;
        EXPECT_EQ(tree.free[static_cast<size_t>(p)], n.edge == EdgeType::Unconstrained)
            << n.name << " cost " << tree.cost[static_cast<size_t>(p)];
      }
    }
}
