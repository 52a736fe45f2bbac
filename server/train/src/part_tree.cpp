#include "mhg/train/part_tree.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mhg::train {

namespace {

struct Motion {
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();
};

// The rigid motion that best carries `from` onto `to` (Kabsch).
Motion kabsch(const std::vector<Vec3>& from, const std::vector<Vec3>& to) {
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();
  for (size_t i = 0; i < from.size(); ++i) a += from[i], b += to[i];
  a /= static_cast<double>(from.size());
  b /= static_cast<double>(from.size());
  Mat3 H = Mat3::Zero();
  for (size_t i = 0; i < from.size(); ++i) H += (from[i] - a) * (to[i] - b).transpose();
  const Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  Motion m;
  m.R = svd.matrixV() * D * svd.matrixU().transpose();
  m.t = b - m.R * a;
  return m;
}

// The point moving alike under A's and B's motions at every time, and the RMS of how far
// apart the two carry it.
std::pair<Vec3, double> joint(const std::vector<Motion>& A, const std::vector<Motion>& B) {
  const size_t k = A.size();
  Eigen::MatrixXd M(3 * k, 3);
  Eigen::VectorXd r(3 * k);
  for (size_t s = 0; s < k; ++s) {  // (R_B - R_A) p = t_A - t_B
    M.block<3, 3>(3 * s, 0) = B[s].R - A[s].R;
    r.segment<3>(3 * s) = A[s].t - B[s].t;
  }
  const Vec3 p = M.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(r);
  return {p, std::sqrt((M * p - r).squaredNorm() / static_cast<double>(k))};
}

}  // namespace

PartTree buildPartTree(const DeformationSource& source, const std::vector<int>& labels, int parts,
                       double translationRange, const PartTreeOptions& o) {
  const GaussianCloud& c = source.canonical();
  if (labels.size() != c.size()) throw std::invalid_argument("part tree: labels do not match the Gaussians");
  if (parts < 1 || o.times < 2) throw std::invalid_argument("part tree: needs a part and two times");
  const double T = std::max(translationRange, 1e-9);
  std::vector<std::vector<size_t>> members(static_cast<size_t>(parts));
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i] >= 0 && labels[i] < parts) members[static_cast<size_t>(labels[i])].push_back(i);
  for (int p = 0; p < parts; ++p)
    if (members[static_cast<size_t>(p)].size() < 3) throw std::invalid_argument("part tree: a part has fewer than 3 Gaussians");

  std::vector<std::vector<Motion>> motion(static_cast<size_t>(parts));
  for (int s = 0; s < o.times; ++s) {
    const DeformedState at = source.at(static_cast<double>(s) / (o.times - 1));
    for (int p = 0; p < parts; ++p) {
      std::vector<Vec3> from, to;
      for (size_t i : members[static_cast<size_t>(p)]) {
        from.push_back(c.position(i).cast<double>());
        to.push_back(at.positions[i].cast<double>());
      }
      motion[static_cast<size_t>(p)].push_back(kabsch(from, to));
    }
  }
  PartTree tree;
  // A joint's cost is symmetric (the point moves alike under both parts), so costs cannot tell
  // which of two parts hangs from the other: the root is the body, the largest part.
  tree.root = 0;
  for (int p = 1; p < parts; ++p)
    if (members[static_cast<size_t>(p)].size() > members[static_cast<size_t>(tree.root)].size()) tree.root = p;

  // cost[a][b]: hanging b from a.
  std::vector<std::vector<double>> cost(static_cast<size_t>(parts), std::vector<double>(static_cast<size_t>(parts)));
  std::vector<std::vector<Vec3>> pivot(static_cast<size_t>(parts), std::vector<Vec3>(static_cast<size_t>(parts)));
  for (int a = 0; a < parts; ++a)
    for (int b = 0; b < parts; ++b) {
      if (a == b) continue;
      const auto [p, rms] = joint(motion[static_cast<size_t>(a)], motion[static_cast<size_t>(b)]);
      cost[static_cast<size_t>(a)][static_cast<size_t>(b)] = rms / T;
      pivot[static_cast<size_t>(a)][static_cast<size_t>(b)] = p;
    }
  const double inf = std::numeric_limits<double>::infinity();
  tree.parent.assign(static_cast<size_t>(parts), -1);
  tree.free.assign(static_cast<size_t>(parts), false);
  tree.cost.assign(static_cast<size_t>(parts), 0.0);
  tree.pivot.assign(static_cast<size_t>(parts), Vec3::Zero());
  std::vector<std::vector<bool>> banned(static_cast<size_t>(parts), std::vector<bool>(static_cast<size_t>(parts), false));
  auto choose = [&](int b) {
    int best = -1;
    double bc = inf;
    for (int a = 0; a < parts; ++a)
      if (a != b && !banned[static_cast<size_t>(b)][static_cast<size_t>(a)] && cost[static_cast<size_t>(a)][static_cast<size_t>(b)] < bc)
        bc = cost[static_cast<size_t>(a)][static_cast<size_t>(b)], best = a;
    return best;
  };
  for (int b = 0; b < parts; ++b)
    if (b != tree.root) tree.parent[static_cast<size_t>(b)] = choose(b);
  // Break cycles: in each, the part whose next-best parent costs least extra moves to it.
  for (int guard = 0; guard < parts * parts; ++guard) {
    std::vector<int> cycle;
    for (int start = 0; start < parts && cycle.empty(); ++start) {
      std::vector<int> path;
      std::vector<char> on(static_cast<size_t>(parts), 0);
      int x = start;
      while (x >= 0 && x != tree.root && !on[static_cast<size_t>(x)]) {
        on[static_cast<size_t>(x)] = 1;
        path.push_back(x);
        x = tree.parent[static_cast<size_t>(x)];
      }
      if (x >= 0 && x != tree.root && on[static_cast<size_t>(x)])
        cycle.assign(std::find(path.begin(), path.end(), x), path.end());
    }
    if (cycle.empty()) break;
    int move = -1, to = -1;
    double extra = inf;
    for (int b : cycle) {
      for (int a : cycle) banned[static_cast<size_t>(b)][static_cast<size_t>(a)] = true;
      const int alt = choose(b);
      for (int a : cycle) banned[static_cast<size_t>(b)][static_cast<size_t>(a)] = false;
      if (alt < 0) continue;
      const double e = cost[static_cast<size_t>(alt)][static_cast<size_t>(b)] -
                       cost[static_cast<size_t>(tree.parent[static_cast<size_t>(b)])][static_cast<size_t>(b)];
      if (e < extra) extra = e, move = b, to = alt;
    }
    tree.parent[static_cast<size_t>(move)] = to;
  }
  for (int b = 0; b < parts; ++b) {
    if (b == tree.root) continue;
    const size_t i = static_cast<size_t>(b);
    const size_t a = static_cast<size_t>(tree.parent[i]);
    tree.cost[i] = cost[a][i];
    tree.pivot[i] = pivot[a][i];
    if (tree.cost[i] > o.freeCost) {
      tree.free[i] = true;
      tree.parent[i] = tree.root;
      tree.cost[i] = cost[static_cast<size_t>(tree.root)][i];
      tree.pivot[i] = pivot[static_cast<size_t>(tree.root)][i];
    }
  }
  return tree;
}

}  // namespace mhg::train
