#include "mhg/cluster/hdbscan.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

#include "condensed_tree.h"
#include "neighbours.h"
#include "spanning_tree.h"

namespace mhg::cluster {

namespace {

HdbscanResult exact(const float* points, size_t n, size_t dims, const HdbscanOptions& o) {
  HdbscanResult r;
  if (n == 0) return r;
  const size_t minSamples = o.minSamples ? o.minSamples : o.minClusterSize;
  const detail::Neighbours neighbours(points, n, dims, o.useTree);
  const std::vector<float> core = neighbours.kthDistances(minSamples);
  std::vector<detail::Edge> edges = detail::mutualReachabilityTree(points, n, dims, core);
  for (detail::Edge& e : edges) e.weight = std::max(e.weight, o.minDistance);
  const bool oneSpot =
      std::all_of(edges.begin(), edges.end(), [&](const detail::Edge& e) { return e.weight <= o.minDistance; });
  if (n < o.minClusterSize || oneSpot) {
    r.labels.assign(n, 0);
    r.clusters = 1;
    r.stability.assign(1, 0.0);
    return r;
  }
  const detail::CondensedTree tree = detail::condense(std::move(edges), n, o.minClusterSize);
  detail::FlatClusters flat = detail::selectClusters(tree, o.allowSingleCluster);
  r.labels = std::move(flat.labels);
  r.stability = std::move(flat.stability);
  r.clusters = static_cast<int>(r.stability.size());
  return r;
}

}  // namespace

HdbscanResult hdbscan(const float* points, size_t n, size_t dims, const HdbscanOptions& o) {
  if (o.minClusterSize < 2) throw std::invalid_argument("hdbscan: min_cluster_size must be at least 2");
  if (o.exactLimit < 2) throw std::invalid_argument("hdbscan: exact_limit must be at least 2");
  if (!(o.minDistance >= 0)) throw std::invalid_argument("hdbscan: min_distance must be at least 0");
  if (dims == 0 && n > 0) throw std::invalid_argument("hdbscan: points need at least one dimension");
  for (size_t i = 0; i < n * dims; ++i)
    if (!std::isfinite(points[i]))
      throw std::invalid_argument("hdbscan: point " + std::to_string(i / dims) + " has a non-finite coordinate");
  if (n <= o.exactLimit) return exact(points, n, dims, o);

  // A uniform subsample of exactLimit points, clustered exactly; the rest follow their
  // nearest sampled point.
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::mt19937_64 rng(o.seed);
  for (size_t i = 0; i < o.exactLimit; ++i) std::swap(order[i], order[i + rng() % (n - i)]);
  std::vector<size_t> sample(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(o.exactLimit));
  std::sort(sample.begin(), sample.end());
  std::vector<float> rows(sample.size() * dims);
  for (size_t s = 0; s < sample.size(); ++s)
    std::copy_n(points + sample[s] * dims, dims, rows.data() + s * dims);
  HdbscanResult sub = exact(rows.data(), sample.size(), dims, o);
  HdbscanResult r;
  r.clusters = sub.clusters;
  r.stability = std::move(sub.stability);
  r.labels.assign(n, -1);
  std::vector<char> inSample(n, 0);
  for (size_t s = 0; s < sample.size(); ++s) {
    r.labels[sample[s]] = sub.labels[s];
    inSample[sample[s]] = 1;
  }
  const detail::Neighbours neighbours(rows.data(), sample.size(), dims, o.useTree);
  for (size_t i = 0; i < n; ++i)
    if (!inSample[i]) r.labels[i] = sub.labels[neighbours.nearest(points + i * dims)];
  return r;
}

}  // namespace mhg::cluster
