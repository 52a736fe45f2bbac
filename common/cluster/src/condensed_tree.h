#pragma once
// From a spanning tree to clusters: the single-linkage hierarchy, condensed to the splits in
// which both sides keep at least min_cluster_size points (the rest "fall out" as points), then
// the flat clustering of most excess of mass.
#include <cstddef>
#include <vector>

#include "spanning_tree.h"

namespace mhg::cluster::detail {

// One row of the condensed tree. Clusters are numbered from n (the root, all points) upwards,
// every child after its parent; points are 0 .. n-1. lambda = 1 / distance at which `child`
// leaves `parent` (as a point falling out, or as a new cluster).
struct CondensedEdge {
  size_t parent = 0, child = 0;
  double lambda = 0;
  size_t size = 0;  // points in `child`
};

struct CondensedTree {
  size_t points = 0;    // n
  size_t clusters = 0;  // clusters n .. n + clusters - 1
  std::vector<CondensedEdge> edges;
};

// `edges`: a spanning tree of n points (any order).
CondensedTree condense(std::vector<Edge> edges, size_t n, size_t minClusterSize);

struct FlatClusters {
  std::vector<int> labels;         // per point, -1 for noise
  std::vector<double> stability;   // per label
};

// Excess-of-mass selection; the root is a candidate only with `allowRoot` (then, if chosen,
// every point is in it).
FlatClusters selectClusters(const CondensedTree& tree, bool allowRoot);

}  // namespace mhg::cluster::detail
