#pragma once
// The hierarchy as a Graphviz graph: a box per node in its colour (name, id, layer, Gaussian
// count), an arrow per edge labelled and styled by type (uc dashed, rc solid, nc bold). What
// `mhg-ctl nodes --dot` prints and the hierarchy stages draw (dot -Tpng).
#include <string>

#include "mhg/hierarchy/motion_tree.h"

namespace mhg {

// `title` names the graph; the caption adds the Gaussian, node and layer counts.
std::string toDot(const MotionTree& tree, const std::string& title);

}  // namespace mhg
