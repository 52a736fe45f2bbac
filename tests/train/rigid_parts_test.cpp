// Rigid parts from the ground-truth motion of the built-in scenes, scored by mean IoU against
// the true parts (one-to-one matching), and the features are what they claim (equal along a part).
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "../support/synth_data.h"
#include "mhg/bundle/model_bundle.h"
#include "mhg/cluster/matching.h"
#include "mhg/train/rigid_parts.h"

namespace fs = std::filesystem;
using namespace mhg;


TEST(RigidParts, FeaturesAreEqualAlongARigidPart) {
  test::TempDir dir;
  const auto source = train::openGroundTruthSource(test::synthGroundTruth(dir, "robot_arm", 1));
  const std::vector<float> f = train::rigidMotionFeatures(*source, 8, 0, 1.0);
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
    const auto source = train::openGroundTruthSource(test::synthGroundTruth(dir, scene, seed));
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
