// Refinement (paper Sec. 3.4) on the built-in scenes' ground truth: nothing fires on the true
// hierarchy, and each operation fires on a true hierarchy broken on purpose and mends it.
#include <gtest/gtest.h>

#include <filesystem>

#include "../support/synth_data.h"
#include "mhg/cluster/matching.h"
#include "mhg/dataset/dnerf.h"
#include "mhg/train/refinement.h"

namespace fs = std::filesystem;
using namespace mhg;

namespace {

struct Truth {
  std::unique_ptr<train::DeformationSource> source;
  MotionTree tree;
  std::vector<int32_t> nodeOf;
  train::Trajectories motion;
};

Truth truthOf(const test::TempDir& dir, const std::string& scene, unsigned seed) {
  Truth t;
  const std::string data = test::synthGroundTruth(dir, scene, seed);
  t.source = train::openGroundTruthSource(data);
  t.tree = readBundle((fs::path(data) / "gt").string()).tree;
  t.nodeOf = t.source->canonical().nodeIds;
  t.motion = train::Trajectories::sample(*t.source, 64, train::translationRange(*t.source, 64));
  return t;
}

int named(const MotionTree& tree, const std::string& name) {
  for (const MotionNode& n : tree.nodes())
    if (n.name == name) return n.id;
  ADD_FAILURE() << "no node " << name;
  return 0;
}

// A hierarchy edited by the test: nodes by parent link, renumbered breadth-first.
struct Edit {
  std::vector<MotionNode> nodes;
  std::vector<int32_t> nodeOf;

  explicit Edit(const Truth& t) : nodes(t.tree.nodes()), nodeOf(t.nodeOf) {}

  int add(int parent, EdgeType edge, const std::string& name) {
    MotionNode n;
    n.id = static_cast<int>(nodes.size());
    n.parent = parent;
    n.edge = edge;
    n.name = name;
    nodes.push_back(n);
    return n.id;
  }
  // `from`'s Gaussians and children go to `into`; `from` is dropped.
  void fuse(int into, int from) {
    for (int32_t& n : nodeOf)
      if (n == from) n = into;
    for (MotionNode& n : nodes)
      if (n.parent == from) n.parent = into;
    nodes[static_cast<size_t>(from)].parent = -2;
  }
  std::pair<MotionTree, std::vector<int32_t>> build() const {
    std::vector<int> order{0}, id(nodes.size(), -1);
    id[0] = 0;
    for (size_t k = 0; k < order.size(); ++k)
      for (size_t c = 0; c < nodes.size(); ++c)
        if (nodes[c].parent == order[k]) id[c] = static_cast<int>(order.size()), order.push_back(static_cast<int>(c));
    std::vector<MotionNode> out;
    for (size_t k = 0; k < order.size(); ++k) {
      MotionNode n = nodes[static_cast<size_t>(order[k])];
      n.id = static_cast<int>(k);
      n.parent = n.parent >= 0 ? id[static_cast<size_t>(n.parent)] : -1;
      n.layer = n.parent >= 0 ? out[static_cast<size_t>(n.parent)].layer + 1 : 0;
      out.push_back(n);
    }
    std::vector<int32_t> of(nodeOf.size());
    for (size_t i = 0; i < of.size(); ++i) of[i] = id[static_cast<size_t>(nodeOf[i])];
    return {MotionTree(std::move(out)), of};
  }
};

std::string describe(const std::vector<train::RefineOperation>& ops) {
  std::string s;
  for (const train::RefineOperation& o : ops)
    s += "  " + o.kind + " node " + std::to_string(o.node) + " other " + std::to_string(o.other) + " gaussians " +
         std::to_string(o.gaussians) + " value " + std::to_string(o.value) + " (" + std::to_string(o.threshold) + ") " +
         o.detail + "\n";
  return s;
}

size_t count(const std::vector<train::RefineOperation>& ops, const std::string& kind) {
  return static_cast<size_t>(std::count_if(ops.begin(), ops.end(), [&](const auto& o) { return o.kind == kind; }));
}

double mIoU(const std::vector<int32_t>& found, const std::vector<int32_t>& truth) {
  return cluster::matchParts(std::vector<int>(found.begin(), found.end()), std::vector<int>(truth.begin(), truth.end()))
      .meanIoU;
}

// The refined hierarchy has the truth's parts, parents and edge types.
void expectTruth(const train::RefinedHierarchy& r, const Truth& t) {
  ASSERT_EQ(r.tree.validate(), "");
  EXPECT_EQ(r.tree.size(), t.tree.size()) << describe(r.operations);
  EXPECT_GE(mIoU(r.nodeOf, t.nodeOf), 0.99) << describe(r.operations);
  const cluster::PartMatch m = cluster::matchParts(std::vector<int>(r.nodeOf.begin(), r.nodeOf.end()),
                                                   std::vector<int>(t.nodeOf.begin(), t.nodeOf.end()));
  std::vector<int> truthOf(static_cast<size_t>(r.tree.size()), -1);
  for (size_t k = 0; k < m.matched.size(); ++k)
    if (m.matched[k] >= 0 && m.matched[k] < r.tree.size()) truthOf[static_cast<size_t>(m.matched[k])] = m.truthLabels[k];
  for (const MotionNode& n : r.tree.nodes()) {
    const int truth = truthOf[static_cast<size_t>(n.id)];
    if (n.parent < 0 || truth < 0) continue;
    EXPECT_EQ(truthOf[static_cast<size_t>(n.parent)], t.tree.node(truth).parent) << t.tree.node(truth).name;
    EXPECT_STREQ(edgeTypeName(n.edge), edgeTypeName(t.tree.node(truth).edge)) << t.tree.node(truth).name;
  }
}

// The part's Gaussians above its centroid's height go to node `half`.
void cutAcross(Edit& e, const Truth& t, int part, int half) {
  double mid = 0;
  size_t n = 0;
  for (size_t i = 0; i < e.nodeOf.size(); ++i)
    if (e.nodeOf[i] == part) mid += t.motion.canonical[i].z(), ++n;
  mid /= static_cast<double>(n);
  for (size_t i = 0; i < e.nodeOf.size(); ++i)
    if (e.nodeOf[i] == part && t.motion.canonical[i].z() > mid) e.nodeOf[i] = half;
}

}  // namespace

TEST(Refinement, NothingFiresOnTheTrueHierarchy) {
  test::TempDir dir;
  for (const char* scene : {"robot_arm", "pendulum"})
    for (unsigned seed : {1u, 2u, 3u}) {
      SCOPED_TRACE(std::string(scene) + " seed " + std::to_string(seed));
      const Truth t = truthOf(dir, scene, seed);
      const train::RefinedHierarchy r = train::refineHierarchy(t.motion, t.tree, t.nodeOf, {});
      EXPECT_TRUE(r.operations.empty()) << describe(r.operations);
      expectTruth(r, t);
    }
}

TEST(Refinement, APartCutInTwoIsMergedOrRemoved) {
  test::TempDir dir;
  const Truth t = truthOf(dir, "robot_arm", 1);
  for (EdgeType cut : {EdgeType::Rigid, EdgeType::NonRigid}) {
    for (bool sibling : {true, false}) {
      SCOPED_TRACE(std::string(sibling ? "a sibling " : "a child ") + edgeTypeName(cut));
      Edit e(t);
      const int link = named(t.tree, "link2");
      const int half = e.add(sibling ? t.tree.node(link).parent : link, cut, "half");
      cutAcross(e, t, link, half);
      const auto [tree, nodeOf] = e.build();
      const train::RefinedHierarchy r = train::refineHierarchy(t.motion, tree, nodeOf, {});
      EXPECT_EQ(count(r.operations, sibling ? "merge" : "remove"), 1u) << describe(r.operations);
      expectTruth(r, t);
    }
  }
}

// What the masks call two parts stays two nodes however alike they move; one part's two
// nodes are still joined.
TEST(Refinement, NodesOfTwoMaskPartsAreNeverJoined) {
  test::TempDir dir;
  const Truth t = truthOf(dir, "robot_arm", 1);
  for (bool sibling : {true, false}) {
    SCOPED_TRACE(sibling ? "a sibling" : "a child");
    Edit e(t);
    const int link = named(t.tree, "link2");
    const int half = e.add(sibling ? t.tree.node(link).parent : link, EdgeType::Rigid, "half");
    cutAcross(e, t, link, half);
    const auto [tree, nodeOf] = e.build();
    train::RefineOptions o;
    o.maskPart.assign(static_cast<size_t>(tree.size()), 0);
    for (const MotionNode& m : tree.nodes()) o.maskPart[static_cast<size_t>(m.id)] = m.id + 1;
    const train::RefinedHierarchy apart = train::refineHierarchy(t.motion, tree, nodeOf, o);
    EXPECT_EQ(count(apart.operations, "merge") + count(apart.operations, "remove"), 0u) << describe(apart.operations);
    EXPECT_EQ(apart.tree.size(), tree.size());
    // The same part: joined as without masks.
    o.maskPart[static_cast<size_t>(named(tree, "half"))] = o.maskPart[static_cast<size_t>(named(tree, "link2"))];
    const train::RefinedHierarchy joined = train::refineHierarchy(t.motion, tree, nodeOf, o);
    EXPECT_EQ(count(joined.operations, "merge") + count(joined.operations, "remove"), 1u) << describe(joined.operations);
    expectTruth(joined, t);
  }
}

TEST(Refinement, TwoFusedPartsAreSplit) {
  test::TempDir dir;
  const Truth t = truthOf(dir, "robot_arm", 2);
  for (const auto& [into, from] : {std::pair<std::string, std::string>{"link2", "link3"}, {"finger_left", "finger_right"}}) {
    SCOPED_TRACE(from + " fused into " + into);
    Edit e(t);
    e.fuse(named(t.tree, into), named(t.tree, from));
    const auto [tree, nodeOf] = e.build();
    const train::RefinedHierarchy r = train::refineHierarchy(t.motion, tree, nodeOf, {});
    EXPECT_EQ(count(r.operations, "split"), 1u) << describe(r.operations);
    EXPECT_GE(mIoU(r.nodeOf, t.nodeOf), 0.98) << describe(r.operations);
    EXPECT_EQ(r.tree.size(), t.tree.size());
    // A link and the next one down come apart as parent and rc child (fused siblings come
    // apart as parent and child too: the paper's split puts the second half one layer down).
    if (into == "link2") {
      expectTruth(r, t);
      // The split-off link starts at rest against its parent, the others keep their networks.
      EXPECT_EQ(std::count(r.atRest.begin(), r.atRest.end(), true), 1);
    }
  }
}

TEST(Refinement, GaussiansInTheWrongNodeAreReassigned) {
  test::TempDir dir;
  const Truth t = truthOf(dir, "robot_arm", 3);
  Edit e(t);
  const int from = named(t.tree, "link3"), to = named(t.tree, "link2");
  size_t moved = 0, k = 0;
  for (size_t i = 0; i < e.nodeOf.size(); ++i)
    if (e.nodeOf[i] == from && k++ % 20 == 0) e.nodeOf[i] = to, ++moved;  // 5%
  ASSERT_GT(moved, 5u);
  const auto [tree, nodeOf] = e.build();
  const train::RefinedHierarchy r = train::refineHierarchy(t.motion, tree, nodeOf, {});
  EXPECT_GE(count(r.operations, "reassign"), 1u) << describe(r.operations);
  EXPECT_EQ(count(r.operations, "split") + count(r.operations, "merge") + count(r.operations, "remove"), 0u)
      << describe(r.operations);
  expectTruth(r, t);
}

TEST(Refinement, AStillChildIsRemovedAndAWrongEdgeCorrected) {
  test::TempDir dir;
  const Truth t = truthOf(dir, "pendulum", 1);
  {
    SCOPED_TRACE("a still child of the stand");
    Edit e(t);
    const int stand = named(t.tree, "stand");
    const int still = e.add(stand, EdgeType::Rigid, "still");
    size_t k = 0;
    for (size_t i = 0; i < e.nodeOf.size(); ++i)
      if (e.nodeOf[i] == stand && k++ % 3 == 0) e.nodeOf[i] = still;
    const auto [tree, nodeOf] = e.build();
    const train::RefinedHierarchy r = train::refineHierarchy(t.motion, tree, nodeOf, {});
    EXPECT_EQ(count(r.operations, "remove"), 1u) << describe(r.operations);
    expectTruth(r, t);
  }
  {
    SCOPED_TRACE("the ball marked rc");
    Edit e(t);
    e.nodes[static_cast<size_t>(named(t.tree, "ball"))].edge = EdgeType::Rigid;
    const auto [tree, nodeOf] = e.build();
    const train::RefinedHierarchy r = train::refineHierarchy(t.motion, tree, nodeOf, {});
    ASSERT_EQ(count(r.operations, "edge"), 1u) << describe(r.operations);
    expectTruth(r, t);
  }
}

TEST(Refinement, ANodeRemovedIntoASmallerParentLeavesItsNetworkToIt) {
  test::TempDir dir;
  const Truth t = truthOf(dir, "robot_arm", 1);
  // link2 keeps a tenth of its Gaussians; the rest become a child of it that moves alike.
  Edit e(t);
  const int link = named(t.tree, "link2");
  const int rest = e.add(link, EdgeType::Rigid, "rest");
  size_t k = 0;
  for (size_t i = 0; i < e.nodeOf.size(); ++i)
    if (e.nodeOf[i] == link && k++ % 10 != 0) e.nodeOf[i] = rest;
  const auto [tree, nodeOf] = e.build();
  const int restId = named(tree, "rest");
  const train::RefinedHierarchy r = train::refineHierarchy(t.motion, tree, nodeOf, {});
  ASSERT_EQ(count(r.operations, "remove"), 1u) << describe(r.operations);
  expectTruth(r, t);
  EXPECT_NE(std::find(r.networkFrom.begin(), r.networkFrom.end(), restId), r.networkFrom.end())
      << "the larger one's network carries the joined node";
}

TEST(Refinement, ARefinementThatLeavesOneNodeGivesAValidRootOnlyTree) {
  test::TempDir dir;
  const Truth t = truthOf(dir, "pendulum", 2);
  train::RefineOptions o;
  o.remove = 1e9;  // everything moves with its parent, and nothing splits
  o.split = 1e9;
  const train::RefinedHierarchy r = train::refineHierarchy(t.motion, t.tree, t.nodeOf, o);
  ASSERT_EQ(r.tree.validate(), "");
  EXPECT_EQ(r.tree.size(), 1);
  EXPECT_EQ(r.networkFrom, std::vector<int>{0});
  for (int32_t n : r.nodeOf) ASSERT_EQ(n, 0);
}
