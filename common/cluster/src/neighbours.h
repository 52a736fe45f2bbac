#pragma once
// Nearest-neighbour queries over one point set: a k-d tree (nanoflann) or brute force, with
// the same answers (ties aside), so the tree can be tested against the definition.
#include <cstddef>
#include <memory>
#include <vector>

namespace mhg::cluster::detail {

class Neighbours {
 public:
  // `points`: n rows of `dims` floats, alive as long as this object.
  Neighbours(const float* points, size_t n, size_t dims, bool useTree);
  ~Neighbours();
  Neighbours(const Neighbours&) = delete;
  Neighbours& operator=(const Neighbours&) = delete;

  // Per point of the set, the Euclidean distance to its k-th nearest point of the set, the
  // point itself counted as the first (k >= 1; k past n gives the farthest).
  std::vector<float> kthDistances(size_t k) const;
  // The k nearest points of the set to `p`, nearest first (tree only).
  void query(const float* p, size_t k, size_t* idx, float* d2) const;
  // Index of the point of the set nearest to `query` (dims floats).
  size_t nearest(const float* query) const;

 private:
  struct Tree;
  const float* points_;
  size_t n_, dims_;
  std::unique_ptr<Tree> tree_;
};

// Squared Euclidean distance between two rows of `dims` floats.
inline float squaredDistance(const float* a, const float* b, size_t dims) {
  float s = 0;
  for (size_t d = 0; d < dims; ++d) {
    const float e = a[d] - b[d];
    s += e * e;
  }
  return s;
}

}  // namespace mhg::cluster::detail
