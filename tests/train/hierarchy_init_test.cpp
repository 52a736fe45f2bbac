// The initial hierarchy (rigid parts, their kinematic tree, edge types) from the ground-truth
// motion of the built-in scenes: its nodes are the true parts, its parents and edge types the
// true ones, and the local motion it distils the networks from carries every node as its part
// moves.
#include <gtest/gtest.h>

#include <filesystem>

#include "../support/synth_data.h"
#include "mhg/cluster/matching.h"
#include "mhg/hierarchy/motion_engine.h"
#include "mhg/dataset/dnerf.h"
#include "mhg/train/hierarchy_init.h"
#include "mhg/train/mask_parts.h"

namespace fs = std::filesystem;
using namespace mhg;


TEST(HierarchyInit, TheBuiltInScenesTreesAreFound) {
  test::TempDir dir;
  for (const char* scene : {"robot_arm", "pendulum"})
    for (unsigned seed : {1u, 2u, 3u}) {
      SCOPED_TRACE(std::string(scene) + " seed " + std::to_string(seed));
      const std::string data = test::synthGroundTruth(dir, scene, seed);
      const auto source = train::openGroundTruthSource(data);
      const train::InitialHierarchy h = train::initHierarchy(*source, {});
      ASSERT_EQ(h.tree.validate(), "");
      const MotionTree truth = readBundle((fs::path(data) / "gt").string()).tree;
      ASSERT_EQ(h.tree.size(), truth.size());
      const std::vector<int32_t>& ids = source->canonical().nodeIds;
      const cluster::PartMatch m =
          cluster::matchParts(std::vector<int>(h.nodeOf.begin(), h.nodeOf.end()), std::vector<int>(ids.begin(), ids.end()));
      EXPECT_GE(m.meanIoU, 0.99);
      std::vector<int> truthOf(static_cast<size_t>(h.tree.size()), -1);
      for (size_t k = 0; k < m.matched.size(); ++k) truthOf[static_cast<size_t>(m.matched[k])] = m.truthLabels[k];
      EXPECT_EQ(truthOf[0], 0) << "the body is the root";
      for (const MotionNode& n : h.tree.nodes()) {
        if (n.parent < 0) continue;
        const MotionNode& t = truth.node(truthOf[static_cast<size_t>(n.id)]);
        EXPECT_EQ(truthOf[static_cast<size_t>(n.parent)], t.parent) << t.name;
        EXPECT_STREQ(edgeTypeName(n.edge), edgeTypeName(t.edge))
            << t.name << ": residual " << h.motions.residual[static_cast<size_t>(n.id)] << ", joint "
            << h.partTree.cost[static_cast<size_t>(std::find(h.nodeOfPart.begin(), h.nodeOfPart.end(), n.id) -
                                                   h.nodeOfPart.begin())];
        if (n.edge != EdgeType::Rigid) continue;
        // The joint is a point both parts carry alike, and it sits at the part (a hinge leaves
        // it free along the axis: the one nearest the part's centroid).
        for (double tau : {0.1, 0.4, 0.9}) {
          const Rigid a = h.motions.at(n.parent, tau), b = h.motions.at(n.id, tau);
          EXPECT_LT((a.apply(n.canonicalCenter) - b.apply(n.canonicalCenter)).norm(), 2e-3 * h.ranges.position) << t.name;
        }
        EXPECT_LT((n.canonicalCenter - n.anchor).norm(), 0.5 * h.ranges.position) << t.name;
      }
      EXPECT_GT(h.ranges.translation, 0);
    }
}

TEST(HierarchyInit, ItsLocalMotionCarriesEveryNodeAsItsPartMoves) {
  test::TempDir dir;
  const auto source = train::openGroundTruthSource(test::synthGroundTruth(dir, "robot_arm", 2));
  const train::InitialHierarchy h = train::initHierarchy(*source, {});
  const MotionEngine engine(std::make_shared<const MotionTree>(h.tree), train::partLocalMotion(h));
  double worst = 0;
  for (double t : {0.0, 0.13, 0.5, 0.77, 1.0})
    for (const MotionNode& n : h.tree.nodes()) {
      const Rigid a = engine.learnedGlobal(n.id, t), b = h.motions.at(n.id, t);
      for (const Vec3& x : {n.anchor, n.canonicalCenter, Vec3(n.anchor + Vec3(0.1, -0.2, 0.3))})
        worst = std::max(worst, (a.apply(x) - b.apply(x)).norm());
    }
  EXPECT_LT(worst, 1e-9 * h.ranges.position + 1e-9);
}

TEST(HierarchyInit, APartCutInTwoIsJoinedAgainAndTheIntactPartsAreNot) {
  test::TempDir dir;
  const auto source = train::openGroundTruthSource(test::synthGroundTruth(dir, "robot_arm", 1));
  const GaussianCloud& c = source->canonical();
  std::vector<int> labels(c.nodeIds.begin(), c.nodeIds.end());
  const int parts = 7;
  const double T = 1.0;
  std::vector<std::string> log;
  int left = 0;
  {  // The intact parts: every one turns against its parent; none joins.
    const train::PartMotions m = train::fitPartMotions(*source, labels, parts, 32, T);
    train::joinStillParts(m, train::buildPartTree(m), 0.02 * 2 * M_PI, 0.02, &left, &log);
    EXPECT_EQ(left, parts);
    EXPECT_TRUE(log.empty()) << log.front();
  }
  // link2 (node 2) cut across its length: its upper half becomes part 7.
  double zMin = 1e9, zMax = -1e9;
  for (size_t i = 0; i < c.size(); ++i)
    if (labels[i] == 2) zMin = std::min(zMin, double(c.position(i).z())), zMax = std::max(zMax, double(c.position(i).z()));
  for (size_t i = 0; i < c.size(); ++i)
    if (labels[i] == 2 && c.position(i).z() > 0.5 * (zMin + zMax)) labels[i] = parts;
  const train::PartMotions m = train::fitPartMotions(*source, labels, parts + 1, 32, T);
  const std::vector<int> joined = train::joinStillParts(m, train::buildPartTree(m), 0.02 * 2 * M_PI, 0.02, &left, &log);
  EXPECT_EQ(left, parts);
  ASSERT_EQ(log.size(), 1u);
  const cluster::PartMatch match =
      cluster::matchParts(joined, std::vector<int>(c.nodeIds.begin(), c.nodeIds.end()));
  EXPECT_DOUBLE_EQ(match.meanIoU, 1.0);
}

TEST(HierarchyInit, TheSegmentsOfABendingFingerAreOnePart) {
  // At 20000 Gaussians HDBSCAN cuts each of robot_arm's bending fingers into segments.
  test::TempDir dir;
  const std::string data = (dir.path() / "arm").string();
  const test::ProcessResult r = test::run({MHG_SYNTH_BIN, "--scene", "robot_arm", "--seed", "2", "--gaussians", "20000",
                                           "--width", "16", "--height", "16", "--train", "2", "--val", "1", "--test", "1",
                                           "--out", data},
                                          120);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto source = train::openGroundTruthSource(data);
  const train::InitialHierarchy h = train::initHierarchy(*source, {});
  EXPECT_FALSE(h.merges.empty());
  EXPECT_EQ(h.tree.size(), 7);
  const std::vector<int32_t>& ids = source->canonical().nodeIds;
  const cluster::PartMatch m =
      cluster::matchParts(std::vector<int>(h.nodeOf.begin(), h.nodeOf.end()), std::vector<int>(ids.begin(), ids.end()));
  EXPECT_GE(m.meanIoU, 0.95);
}

TEST(MaskParts, TheMasksLabelTheGaussiansTheyShow) {
  test::TempDir dir;
  const std::string data = test::synthData(dir, "robot_arm", 3, 3000, 48, 12);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const auto source = train::openGroundTruthSource(data);
  const dataset::Split split = dataset::readSplit(data, "train");
  ASSERT_GE(split.maskLevels(), 1);
  const train::MaskParts p = train::partsFromMasks(*source, split, split.maskLevels(), source->lowPass());
  EXPECT_EQ(p.parts, 7);
  EXPECT_GT(p.shown, 0.3);
  const std::vector<int32_t>& ids = source->canonical().nodeIds;
  const cluster::PartMatch m = cluster::matchParts(p.labels, std::vector<int>(ids.begin(), ids.end()));
  // Interior Gaussians no pixel shows take their nearest shown neighbour's label, which near a
  // joint can be the next part's (0.895 here, 12 views of 48x48).
  EXPECT_GE(m.meanIoU, 0.85);
  for (size_t k = 0; k < m.matched.size(); ++k)  // the finest level's ids are node id + 1
    EXPECT_EQ(p.maskIdOfPart[static_cast<size_t>(m.matched[k])], m.truthLabels[k] + 1);
  EXPECT_THROW(train::partsFromMasks(*source, split, split.maskLevels() + 1, 0.3f), std::invalid_argument);

  // The tree over the masks' parts has the true parents: the first link spins about the base's
  // axis and the second link's joint sits on that axis, so both would fit the base; contact
  // decides.
  train::RigidParts given;
  given.labels = p.labels;
  given.parts = p.parts;
  given.translationRange = train::translationRange(*source, 32);
  const train::InitialHierarchy h = train::initHierarchy(*source, {}, given);
  const MotionTree truth = readBundle((fs::path(data) / "gt").string()).tree;
  const cluster::PartMatch hm =
      cluster::matchParts(std::vector<int>(h.nodeOf.begin(), h.nodeOf.end()), std::vector<int>(ids.begin(), ids.end()));
  std::vector<int> truthOf(static_cast<size_t>(h.tree.size()), -1);
  for (size_t k = 0; k < hm.matched.size(); ++k) truthOf[static_cast<size_t>(hm.matched[k])] = hm.truthLabels[k];
  for (const MotionNode& n : h.tree.nodes()) {
    if (n.parent < 0 || truthOf[static_cast<size_t>(n.id)] < 0) continue;
    const MotionNode& t = truth.node(truthOf[static_cast<size_t>(n.id)]);
    EXPECT_EQ(truthOf[static_cast<size_t>(n.parent)], t.parent) << t.name;
    EXPECT_EQ(isIndependent(n.edge), isIndependent(t.edge)) << t.name;
  }
}

TEST(HierarchyInit, TheMovingGaussiansAreFoundInOneSubtree) {
  test::TempDir dir;
  const auto source = train::openGroundTruthSource(test::synthGroundTruth(dir, "robot_arm", 2));
  const train::InitialHierarchy h = train::initHierarchy(*source, {});
  const train::MovingSubtree m = train::movingSubtree(*source, h.tree, h.nodeOf, h.ranges.position, 32);
  EXPECT_DOUBLE_EQ(m.threshold, 0.05 * h.ranges.position);
  EXPECT_EQ(m.moving + m.still, source->canonical().size());
  EXPECT_GT(m.moving, 0u);
  EXPECT_GT(m.still, 0u);
  // One link's subtree holds the arm that swings, as Lego's shovel node is asked to.
  ASSERT_GE(m.node, 1);
  EXPECT_GE(m.movingShare, 0.8);
  EXPECT_LE(m.stillShare, 0.1);
  // The root alone holds everything and names no node.
  MotionNode only;
  only.name = "root";
  const MotionTree root({only});
  const std::vector<int32_t> all(source->canonical().size(), 0);
  EXPECT_EQ(train::movingSubtree(*source, root, all, h.ranges.position, 8).node, -1);
}

namespace {

// Four blobs of points, each moved by its own rigid motion: a still body (0), a part flying
// and spinning with no joint on anything (1), a part riding on 1 with a small wobble of its
// own that no joint explains (2), and a ball thrown on its own path (3).
class FreePartsSource : public train::DeformationSource {
 public:
  FreePartsSource() {
    const std::vector<Vec3> centres{{0, 0, 0}, {1, 0, 0}, {1.3, 0.2, 0}, {-1, 1, 0}};
    cloud_.resize(4 * 40, 0);
    for (size_t i = 0; i < cloud_.size(); ++i) {
      const Vec3 x = centres[i / 40] + 0.08 * Vec3(std::cos(1.7 * i), std::sin(2.3 * i), std::cos(0.9 * i));
      for (int a = 0; a < 3; ++a) cloud_.positions[3 * i + a] = static_cast<float>(x[a]);
    }
  }
  static Rigid motionOf(int part, double t) {
    const auto spin = [](double angle, const Vec3& axis, const Vec3& about, const Vec3& shift) {
      const Quat q(Eigen::AngleAxisd(angle, axis.normalized()));
      return Rigid{q, about - q * about + shift};
    };
    const Rigid flying = spin(2.5 * t, {0, 0, 1}, {1, 0, 0}, {0.6 * t, 0.5 * std::sin(3 * t), 0.3 * t * t});
    switch (part) {
      case 1: return flying;
      case 2: return flying.compose(spin(0.3 * std::sin(5 * t), {1, 1, 0}, {1.3, 0.2, 0}, {0.25 * std::sin(7 * t), 0.15 * std::cos(4 * t), 0}));
      case 3: return spin(6 * t, {0.3, 1, 0.2}, {-1, 1, 0}, {1.5 * t, -0.4 * t, 2 * t - 2.6 * t * t});
      default: return {};
    }
  }
  const GaussianCloud& canonical() const override { return cloud_; }
  train::DeformedState at(double t) const override {
    train::DeformedState s;
    for (size_t i = 0; i < cloud_.size(); ++i) {
      const Rigid m = motionOf(static_cast<int>(i / 40), t);
      s.positions.push_back(m.apply(cloud_.position(i).cast<double>()).cast<float>());
      s.rotations.push_back(Quatf(m.q.cast<float>()));
    }
    return s;
  }
  std::string description() const override { return "four blobs"; }
  float lowPass() const override { return 0.3f; }

 private:
  GaussianCloud cloud_;
};

}  // namespace

TEST(PartTree, AFreePartHangsFromThePartThatCarriesItsMotionAndOtherwiseFromTheRoot) {
  const FreePartsSource source;
  std::vector<int> labels(source.canonical().size());
  for (size_t i = 0; i < labels.size(); ++i) labels[i] = static_cast<int>(i / 40);
  const train::PartMotions m = train::fitPartMotions(source, labels, 4, 24, train::translationRange(source, 24));
  // 2 moves with 1 but about no joint on it (a wobble about a tilted axis and a slide).
  ASSERT_LT(m.relative[1][2], 0.5 * m.relative[0][2]);
  const train::PartTree tree = train::buildPartTree(m);
  EXPECT_EQ(tree.root, 0);
  for (int p : {1, 2, 3}) EXPECT_TRUE(tree.free[static_cast<size_t>(p)]) << "part " << p << " has no joint";
  EXPECT_EQ(tree.parent[1], 0);
  EXPECT_EQ(tree.parent[2], 1) << "it rides on 1";
  EXPECT_EQ(tree.parent[3], 0) << "the ball moves against every part alike";
  // Without the rule every free part hangs from the root.
  train::PartTreeOptions never;
  never.carried = 0;
  EXPECT_EQ(train::buildPartTree(m, never).parent[2], 0);
}
