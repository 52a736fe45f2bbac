// Rigid parts from the ground-truth motion of the built-in scenes, scored by mean IoU against
// the true parts (one-to-one matching), and the features are what they claim (equal along a part).
#include <gtest/gtest.h>

#include <filesystem>
#include <cmath>
#include <random>
#include <set>

#include "../support/synth_data.h"
#include "mhg/bundle/model_bundle.h"
#include "mhg/cluster/matching.h"
#include "mhg/train/hierarchy_init.h"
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

namespace {

// The true motion with every Gaussian's own rotation jittered by up to `angle` radians about a
// random axis at every time: how a photometrically learned deformation leaves the rotations
// it barely sees, so the rotation features of the parts blur into one continuum.
class JitteredRotations : public train::DeformationSource {
 public:
  JitteredRotations(std::unique_ptr<train::DeformationSource> inner, double angle)
      : inner_(std::move(inner)), angle_(angle) {}
  const GaussianCloud& canonical() const override { return inner_->canonical(); }
  std::string description() const override { return inner_->description() + ", jittered"; }
  float lowPass() const override { return inner_->lowPass(); }
  train::DeformedState at(double t) const override {
    train::DeformedState s = inner_->at(t);
    std::mt19937 rng(static_cast<unsigned>(std::lround(t * 1e6)) + 17u);
    std::normal_distribution<float> axis(0, 1);
    std::uniform_real_distribution<float> amount(0, static_cast<float>(angle_));
    for (Quatf& q : s.rotations) {
      const Vec3f a = Vec3f(axis(rng), axis(rng), axis(rng)).normalized();
      q = (Quatf(Eigen::AngleAxisf(amount(rng), a)) * q).normalized();
    }
    return s;
  }

 private:
  std::unique_ptr<train::DeformationSource> inner_;
  double angle_;
};

// One rigid motion for the whole scene: every Gaussian turns about z and slides with t.
class OneRigidMotion : public train::DeformationSource {
 public:
  explicit OneRigidMotion(std::unique_ptr<train::DeformationSource> inner) : inner_(std::move(inner)) {}
  const GaussianCloud& canonical() const override { return inner_->canonical(); }
  std::string description() const override { return "one rigid motion"; }
  float lowPass() const override { return inner_->lowPass(); }
  train::DeformedState at(double t) const override {
    const GaussianCloud& c = canonical();
    const Quatf q(Eigen::AngleAxisf(static_cast<float>(2.0 * t), Vec3f::UnitZ()));
    train::DeformedState s;
    for (size_t i = 0; i < c.size(); ++i) {
      const float* r = &c.rotations[4 * i];
      s.positions.push_back(q * c.position(i) + Vec3f(static_cast<float>(t), 0, 0));
      s.rotations.push_back(q * Quatf(r[0], r[1], r[2], r[3]).normalized());
    }
    return s;
  }

 private:
  std::unique_ptr<train::DeformationSource> inner_;
};

}  // namespace

// A learned deformation leaves the rotations noisy and the parts' features one blurred
// continuum, whose condensed tree's best answer is the whole set; kept, a 7-part arm becomes
// one node. Split, the parts come back in part; one rigid motion stays one node.
TEST(RigidParts, ABlurredContinuumIsSplitNotTakenWhole) {
  test::TempDir dir;
  const std::string data = test::synthGroundTruth(dir, "robot_arm", 1);
  const JitteredRotations source(train::openGroundTruthSource(data), 1.2);
  const std::vector<int> truth(source.canonical().nodeIds.begin(), source.canonical().nodeIds.end());
  train::RigidPartOptions whole;
  whole.clustering.allowSingleCluster = true;
  const train::RigidParts one = train::findRigidParts(source, whole);
  EXPECT_EQ(one.parts, 1) << "the continuum is taken whole";
  train::RigidPartOptions split;
  split.clustering.allowSingleCluster = false;
  const train::RigidParts parts = train::findRigidParts(source, split);
  EXPECT_GE(parts.parts, 3);
  const double wholeIoU = cluster::matchParts(one.labels, truth).meanIoU;
  const double splitIoU = cluster::matchParts(parts.labels, truth).meanIoU;
  EXPECT_GT(splitIoU, wholeIoU + 0.2) << "split " << splitIoU << ", whole " << wholeIoU;

  // One blob without structure inside has no split to keep: all noise, one node.
  const JitteredRotations rigid(std::make_unique<OneRigidMotion>(train::openGroundTruthSource(data)), 1.2);
  train::HierarchyInitOptions io;
  io.parts.clustering.allowSingleCluster = false;
  const train::InitialHierarchy h = train::initHierarchy(rigid, io);
  EXPECT_EQ(h.tree.size(), 1);
}
