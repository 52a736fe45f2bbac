#include <gtest/gtest.h>

#include "../support/random_tree.h"

using namespace mhg;

namespace {
MotionTree chain() {
  std::vector<MotionNode> n(3);
  for (int i = 0; i < 3; ++i) {
    n[i].id = i;
    n[i].name = "n" + std::to_string(i);
    n[i].parent = i - 1;
    n[i].layer = i;
    n[i].edge = i ? EdgeType::Rigid : EdgeType::Root;
  }
  return MotionTree(n);
}
}  // namespace

TEST(MotionTree, ValidTreesPass) {
  EXPECT_EQ(chain().validate(), "");
  const MotionTree t = test::randomTree(50, 4);
  EXPECT_EQ(t.validate(), "");
  EXPECT_EQ(t.topologicalOrder().size(), 50u);
  std::vector<int> position(50);
  for (size_t i = 0; i < 50; ++i) position[t.topologicalOrder()[i]] = static_cast<int>(i);
  for (const MotionNode& m : t.nodes())
    if (m.parent >= 0) EXPECT_LT(position[m.parent], position[m.id]);
}

TEST(MotionTree, RejectsMalformedTrees) {
  auto expectProblem = [](std::vector<MotionNode> nodes, const std::string& needle) {
    const std::string e = MotionTree(std::move(nodes)).validate();
    EXPECT_NE(e.find(needle), std::string::npos) << "got '" << e << "'";
  };
  std::vector<MotionNode> n = chain().nodes();
  auto twoRoots = n;
  twoRoots[2].parent = -1;
  twoRoots[2].layer = 0;
  twoRoots[2].edge = EdgeType::Root;
  expectProblem(twoRoots, "2 roots");
  auto skip = n;
  skip[2].layer = 3;
  expectProblem(skip, "one layer up");
  auto cycle = n;
  cycle[1].parent = 2;
  cycle[1].layer = 3;
  cycle[2].layer = 4;  // 1 -> 2 -> 1
  expectProblem(cycle, "");
  EXPECT_NE(MotionTree(cycle).validate(), "");
  auto range = n;
  range[2].parent = 9;
  expectProblem(range, "out of range");
  auto edge = n;
  edge[1].edge = EdgeType::Root;
  expectProblem(edge, "edge 'root'");
  auto rootEdge = n;
  rootEdge[0].edge = EdgeType::Rigid;
  expectProblem(rootEdge, "no parent but edge");
  auto ids = n;
  ids[1].id = 5;
  expectProblem(ids, "ids must equal");
  auto names = n;
  names[2].name = "n1";
  expectProblem(names, "repeats the name");
  auto color = n;
  color[0].color[1] = 1.5f;
  expectProblem(color, "colour");
  expectProblem({}, "no nodes");
}

TEST(MotionTree, EdgeNamesRoundTrip) {
  for (EdgeType e : {EdgeType::Root, EdgeType::Unconstrained, EdgeType::Rigid, EdgeType::NonRigid}) {
    EdgeType back;
    ASSERT_TRUE(parseEdgeType(edgeTypeName(e), &back));
    EXPECT_EQ(back, e);
  }
  EdgeType e;
  EXPECT_FALSE(parseEdgeType("rigid", &e));
}
