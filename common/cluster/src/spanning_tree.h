#pragma once
// The minimum spanning tree of a point set under mutual reachability,
// d_mr(a, b) = max(core(a), core(b), |a - b|): Prim's algorithm on the complete graph, exact,
// O(n^2) distances and O(n) memory (the caller bounds n).
#include <cstddef>
#include <vector>

namespace mhg::cluster::detail {

struct Edge {
  size_t a = 0, b = 0;
  float weight = 0;  // the mutual reachability distance
};

// n - 1 edges (none for n < 2), in the order Prim's algorithm adds them.
std::vector<Edge> mutualReachabilityTree(const float* points, size_t n, size_t dims, const std::vector<float>& core);

}  // namespace mhg::cluster::detail
