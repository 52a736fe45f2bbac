#pragma once
// The k nearest points of a point set to each of its points (a k-d tree): neighbourhoods for
// per-point estimates that one point alone would give too noisily.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mhg::cluster {

// `points`: n rows of `dims` floats. Returns n rows of min(k, n) indices, nearest first, each
// point itself first.
std::vector<uint32_t> nearestNeighbours(const float* points, size_t n, size_t dims, size_t k);

// For each of m `queries` (rows of `dims` floats), the index of the nearest of the n `points`.
std::vector<uint32_t> nearestPoints(const float* points, size_t n, const float* queries, size_t m, size_t dims);

}  // namespace mhg::cluster
