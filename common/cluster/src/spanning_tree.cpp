#include "spanning_tree.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "neighbours.h"

namespace mhg::cluster::detail {

std::vector<Edge> mutualReachabilityTree(const float* points, size_t n, size_t dims, const std::vector<float>& core) {
  std::vector<Edge> edges;
  if (n < 2) return edges;
  edges.reserve(n - 1);
  // Squared throughout: max() and < commute with squaring non-negative values.
  std::vector<float> core2(n);
  for (size_t i = 0; i < n; ++i) core2[i] = core[i] * core[i];
  std::vector<float> best(n, std::numeric_limits<float>::infinity());
  std::vector<size_t> from(n, 0);
  // The points not yet in the tree, kept packed so each round scans only them.
  std::vector<size_t> open(n - 1);
  for (size_t i = 1; i < n; ++i) open[i - 1] = i;
  size_t current = 0;
  while (!open.empty()) {
    const float* p = points + current * dims;
    const float c = core2[current];
    size_t pick = 0;
    for (size_t k = 0; k < open.size(); ++k) {
      const size_t j = open[k];
      const float d = std::max({c, core2[j], squaredDistance(p, points + j * dims, dims)});
      if (d < best[j]) best[j] = d, from[j] = current;
      if (best[j] < best[open[pick]]) pick = k;
    }
    const size_t next = open[pick];
    edges.push_back({from[next], next, std::sqrt(best[next])});
    open[pick] = open.back();
    open.pop_back();
    current = next;
  }
  return edges;
}

}  // namespace mhg::cluster::detail
