#pragma once
// HDBSCAN (Campello, Moulavi and Sander 2013; McInnes and Healy 2017): density-based clusters
// of any shape and density, with points in no dense region labelled noise. Mutual reachability
// over core distances (the distance to a point's min_samples-th neighbour, itself included),
// its minimum spanning tree, the condensed tree of clusters of at least min_cluster_size
// points, and the flat clustering of most excess of mass.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mhg::cluster {

struct HdbscanOptions {
  size_t minClusterSize = 5;  // the smallest group of points that counts as a cluster (>= 2)
  size_t minSamples = 0;      // k of the core distance, the point itself included; 0: minClusterSize
  // Above this many points the spanning tree is built exactly on a random subsample of this
  // size and every other point takes the label of its nearest subsample point.
  size_t exactLimit = 20000;
  // The whole set may be selected as one cluster (a single blob is then one cluster rather than
  // its densest cores); when it is, every point is in it.
  bool allowSingleCluster = true;
  // The resolution: points closer than this count as one spot, so float noise on points that
  // coincide (a part standing still) makes no clusters of its own. 0: none.
  float minDistance = 0;
  bool useTree = true;  // k-NN through a k-d tree (false: brute force, the reference)
  uint64_t seed = 1;    // the subsample's draw
};

struct HdbscanResult {
  std::vector<int> labels;  // per point: -1 noise, else a cluster 0 .. clusters-1
  int clusters = 0;
  // Per cluster, its stability (excess of mass), the sum over its points of how long they stay
  // in it, in 1/distance.
  std::vector<double> stability;
};

// `points`: n rows of `dims` floats. Fewer points than min_cluster_size (or all at one spot)
// form one cluster; no points, none. Throws std::invalid_argument for a bad option or a
// non-finite coordinate.
HdbscanResult hdbscan(const float* points, size_t n, size_t dims, const HdbscanOptions& options = {});

}  // namespace mhg::cluster
