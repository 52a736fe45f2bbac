#include "condensed_tree.h"

#include <algorithm>
#include <numeric>

namespace mhg::cluster::detail {

namespace {

// 1 / distance; points at one spot join at an infinite density, kept finite so sums stay numbers.
double lambdaOf(float distance) { return distance > 0 ? 1.0 / distance : 1e30; }

struct Linkage {
  // Merge m (node n + m) joins left[m] and right[m] at dist[m]; node sizes over all 2n - 1.
  std::vector<size_t> left, right, size;
  std::vector<float> dist;
};

Linkage singleLinkage(std::vector<Edge> edges, size_t n) {
  std::stable_sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) { return x.weight < y.weight; });
  Linkage l;
  l.size.assign(2 * n - 1, 1);
  std::vector<size_t> parent(2 * n - 1);
  std::iota(parent.begin(), parent.end(), size_t{0});
  auto find = [&](size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const Edge& e : edges) {
    const size_t a = find(e.a), b = find(e.b), node = n + l.left.size();
    l.left.push_back(a);
    l.right.push_back(b);
    l.dist.push_back(e.weight);
    l.size[node] = l.size[a] + l.size[b];
    parent[a] = parent[b] = node;
  }
  return l;
}

}  // namespace

CondensedTree condense(std::vector<Edge> edges, size_t n, size_t minClusterSize) {
  CondensedTree t;
  t.points = n;
  if (n == 0) return t;
  t.clusters = 1;
  if (n == 1) {
    t.edges.push_back({n, 0, lambdaOf(0), 1});
    return t;
  }
  const Linkage l = singleLinkage(std::move(edges), n);
  const size_t root = 2 * n - 2;
  std::vector<size_t> label(2 * n - 1, 0);
  label[root] = n;
  // Every point under `node` leaves `cluster` at `lambda`.
  std::vector<size_t> stack;
  auto fallOut = [&](size_t node, size_t cluster, double lambda) {
    stack.assign(1, node);
    while (!stack.empty()) {
      const size_t x = stack.back();
      stack.pop_back();
      if (x < n) {
        t.edges.push_back({cluster, x, lambda, 1});
      } else {
        stack.push_back(l.left[x - n]);
        stack.push_back(l.right[x - n]);
      }
    }
  };
  // Top-down: a node is reached only while it is still a cluster (or part of one).
  std::vector<size_t> work{root};
  while (!work.empty()) {
    const size_t node = work.back();
    work.pop_back();
    const size_t a = l.left[node - n], b = l.right[node - n];
    const double lambda = lambdaOf(l.dist[node - n]);
    const bool bigA = l.size[a] >= minClusterSize, bigB = l.size[b] >= minClusterSize;
    const size_t cluster = label[node];
    if (bigA && bigB) {
      for (size_t c : {a, b}) {
        label[c] = n + t.clusters++;
        t.edges.push_back({cluster, label[c], lambda, l.size[c]});
      }
    } else {
      for (size_t c : {a, b}) {
        if (l.size[c] >= minClusterSize) label[c] = cluster;  // the cluster goes on, smaller
        else fallOut(c, cluster, lambda);
      }
    }
    // Depth first, `a` before `b`: a new cluster's number follows its parent's either way.
    for (size_t c : {b, a})
      if (c >= n && l.size[c] >= minClusterSize) work.push_back(c);
  }
  return t;
}

FlatClusters selectClusters(const CondensedTree& t, bool allowRoot) {
  FlatClusters out;
  const size_t n = t.points, k = t.clusters;
  out.labels.assign(n, -1);
  if (k == 0) return out;
  std::vector<double> birth(k, 0), stability(k, 0);
  std::vector<size_t> parentOf(k, 0);
  std::vector<std::vector<size_t>> children(k);
  for (const CondensedEdge& e : t.edges)
    if (e.child >= n) {
      birth[e.child - n] = e.lambda;
      parentOf[e.child - n] = e.parent - n;
      children[e.parent - n].push_back(e.child - n);
    }
  for (const CondensedEdge& e : t.edges) stability[e.parent - n] += (e.lambda - birth[e.parent - n]) * e.size;

  // Leaves first (children are numbered after their parents): keep a cluster when it is at
  // least as stable as the best its descendants can do, else pass their sum up.
  std::vector<char> selected(k, 1);
  std::vector<double> best = stability;
  for (size_t c = k; c-- > 0;) {
    double below = 0;
    for (size_t d : children[c]) below += best[d];
    const bool candidate = c != 0 || allowRoot;
    if (children[c].empty()) continue;
    if (!candidate || below > stability[c]) {
      selected[c] = 0;
      best[c] = below;
    } else {
      std::vector<size_t> stack(children[c]);
      while (!stack.empty()) {
        const size_t d = stack.back();
        stack.pop_back();
        selected[d] = 0;
        stack.insert(stack.end(), children[d].begin(), children[d].end());
      }
    }
  }
  if (!allowRoot && children[0].empty()) selected[0] = 0;  // one blob, and the root may not be chosen
  // Each cluster's selected ancestor (itself included), top-down.
  std::vector<int> label(k, -1);
  int next = 0;
  for (size_t c = 0; c < k; ++c) {
    if (selected[c]) {
      label[c] = next++;
      out.stability.push_back(stability[c]);
    } else if (c > 0) {
      label[c] = label[parentOf[c]];
    }
  }
  for (const CondensedEdge& e : t.edges)
    if (e.child < n) out.labels[e.child] = label[e.parent - n];
  return out;
}

}  // namespace mhg::cluster::detail
