#include "mhg/hierarchy/dot.h"

#include <cstdio>

namespace mhg {

namespace {

// Graphviz double-quoted strings: quotes and backslashes escaped, nothing else special.
std::string quoted(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::string toDot(const MotionTree& tree, const std::string& title) {
  unsigned long long gaussians = 0;
  for (const MotionNode& n : tree.nodes()) gaussians += n.gaussians;
  const std::string t = quoted(title);
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line,
                "digraph \"%s\" {\n  rankdir=TB;\n  node [shape=box, style=\"rounded,filled\", fontname=Helvetica];\n"
                "  edge [fontname=Helvetica];\n  label=\"%s: %llu Gaussians, %d nodes, %d layers\";\n",
                t.c_str(), t.c_str(), gaussians, tree.size(), tree.layerCount());
  out += line;
  for (const MotionNode& n : tree.nodes()) {
    const int r = static_cast<int>(255 * n.color[0]), g = static_cast<int>(255 * n.color[1]),
              b = static_cast<int>(255 * n.color[2]);
    const bool dark = 0.299 * r + 0.587 * g + 0.114 * b < 128;
    std::snprintf(line, sizeof line,
                  "  n%d [label=\"%s\\nid %d, layer %d\\n%llu Gaussians\", fillcolor=\"#%02x%02x%02x\", fontcolor=%s];\n",
                  n.id, quoted(n.name).c_str(), n.id, n.layer, static_cast<unsigned long long>(n.gaussians), r, g, b,
                  dark ? "white" : "black");
    out += line;
  }
  for (const MotionNode& n : tree.nodes()) {
    if (n.parent < 0) continue;
    const char* style = n.edge == EdgeType::Unconstrained ? "dashed" : n.edge == EdgeType::NonRigid ? "bold" : "solid";
    std::snprintf(line, sizeof line, "  n%d -> n%d [label=\" %s\", style=%s];\n", n.parent, n.id, edgeTypeName(n.edge),
                  style);
    out += line;
  }
  return out + "}\n";
}

}  // namespace mhg
