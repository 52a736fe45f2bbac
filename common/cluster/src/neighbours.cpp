#include "neighbours.h"

#include "mhg/cluster/nearest.h"

#include <algorithm>
#include <cmath>
#include <nanoflann.hpp>

namespace mhg::cluster::detail {

namespace {

struct Rows {
  const float* data;
  size_t n, dims;
  size_t kdtree_get_point_count() const { return n; }
  float kdtree_get_pt(size_t i, size_t d) const { return data[i * dims + d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Rows>, Rows, -1, size_t>;

}  // namespace

struct Neighbours::Tree {
  Rows rows;
  Index index;
  Tree(const float* p, size_t n, size_t dims)
      : rows{p, n, dims}, index(static_cast<int>(dims), rows, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}
};

Neighbours::Neighbours(const float* points, size_t n, size_t dims, bool useTree) : points_(points), n_(n), dims_(dims) {
  if (useTree && n > 0) tree_ = std::make_unique<Tree>(points, n, dims);
}

Neighbours::~Neighbours() = default;

std::vector<float> Neighbours::kthDistances(size_t k) const {
  std::vector<float> out(n_, 0.f);
  if (n_ == 0) return out;
  k = std::clamp<size_t>(k, 1, n_);
  std::vector<size_t> idx(k);
  std::vector<float> d2(k);
  std::vector<float> all(tree_ ? 0 : n_);
  for (size_t i = 0; i < n_; ++i) {
    const float* p = points_ + i * dims_;
    float kth;
    if (tree_) {
      const size_t found = tree_->index.knnSearch(p, k, idx.data(), d2.data());
      kth = d2[found - 1];
    } else {
      for (size_t j = 0; j < n_; ++j) all[j] = squaredDistance(p, points_ + j * dims_, dims_);
      std::nth_element(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(k - 1), all.end());
      kth = all[k - 1];
    }
    out[i] = std::sqrt(std::max(0.f, kth));
  }
  return out;
}

void Neighbours::query(const float* p, size_t k, size_t* idx, float* d2) const { tree_->index.knnSearch(p, k, idx, d2); }

size_t Neighbours::nearest(const float* query) const {
  if (tree_) {
    size_t i = 0;
    float d2 = 0;
    tree_->index.knnSearch(query, 1, &i, &d2);
    return i;
  }
  size_t best = 0;
  float bestD = INFINITY;
  for (size_t j = 0; j < n_; ++j) {
    const float d = squaredDistance(query, points_ + j * dims_, dims_);
    if (d < bestD) bestD = d, best = j;
  }
  return best;
}

}  // namespace mhg::cluster::detail

namespace mhg::cluster {

std::vector<uint32_t> nearestNeighbours(const float* points, size_t n, size_t dims, size_t k) {
  k = std::min(k, n);
  std::vector<uint32_t> out(n * k);
  if (k == 0) return out;
  const detail::Neighbours tree(points, n, dims, true);
  std::vector<size_t> idx(k);
  std::vector<float> d2(k);
  for (size_t i = 0; i < n; ++i) {
    tree.query(points + i * dims, k, idx.data(), d2.data());
    // The point itself first, whatever order ties at distance 0 came in.
    const auto self = std::find(idx.begin(), idx.end(), i);
    if (self != idx.end()) std::rotate(idx.begin(), self, self + 1);
    else idx[k - 1] = i, std::rotate(idx.begin(), idx.end() - 1, idx.end());
    for (size_t j = 0; j < k; ++j) out[i * k + j] = static_cast<uint32_t>(idx[j]);
  }
  return out;
}

std::vector<uint32_t> nearestPoints(const float* points, size_t n, const float* queries, size_t m, size_t dims) {
  std::vector<uint32_t> out(n ? m : 0);
  if (n == 0) return out;
  const detail::Neighbours tree(points, n, dims, true);
  for (size_t q = 0; q < out.size(); ++q) out[q] = static_cast<uint32_t>(tree.nearest(queries + q * dims));
  return out;
}

}  // namespace mhg::cluster
