// The hierarchy's Graphviz drawing: what each node and edge says, and names that would break
// the graph's quoting.
#include <gtest/gtest.h>

#include "mhg/hierarchy/dot.h"

using namespace mhg;

TEST(Dot, NodesAndEdgesSayWhatTheyAre) {
  std::vector<MotionNode> nodes(3);
  nodes[0].name = "stand";
  nodes[0].gaussians = 100;
  nodes[0].color = {0, 0, 0};
  nodes[1] = {1, 0, 1, EdgeType::Unconstrained, "ball \"b\"", {1, 1, 1}, Vec3::Zero(), Vec3::Zero(), 20};
  nodes[2] = {2, 1, 2, EdgeType::Rigid, "bob", {1, 0, 0}, Vec3::Zero(), Vec3::Zero(), 5};
  const MotionTree tree(nodes);
  ASSERT_EQ(tree.validate(), "");
  const std::string d = toDot(tree, "pend\\ulum");
  EXPECT_EQ(d.rfind("digraph \"pend\\\\ulum\" {", 0), 0u) << d;
  EXPECT_NE(d.find("125 Gaussians, 3 nodes, 3 layers"), std::string::npos) << d;
  EXPECT_NE(d.find("n0 [label=\"stand\\nid 0, layer 0\\n100 Gaussians\", fillcolor=\"#000000\", fontcolor=white]"),
            std::string::npos) << d;
  EXPECT_NE(d.find("label=\"ball \\\"b\\\"\\nid 1"), std::string::npos) << d;
  EXPECT_NE(d.find("fillcolor=\"#ffffff\", fontcolor=black"), std::string::npos) << d;
  EXPECT_NE(d.find("n0 -> n1 [label=\" uc\", style=dashed]"), std::string::npos) << d;
  EXPECT_NE(d.find("n1 -> n2 [label=\" rc\", style=solid]"), std::string::npos) << d;
  EXPECT_EQ(d.substr(d.size() - 2), "}\n");
}
