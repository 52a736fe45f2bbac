#include "mhg/train/part_tree.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mhg::train {

namespace {
// Contact (in units of S) against joint cost (in units of T) when growing the tree: a gap of a
// tenth of S between two parts counts as 0.001 T of joint residual, a tie-break on true joints
// (0.0001-0.0005 T) that leaves real cost differences (0.002 T and up) alone.
constexpr double kContactWeight = 0.01;
}  // namespace

std::pair<Vec3, double> fitJoint(const std::vector<Rigid>& A, const std::vector<Rigid>& B, const Vec3& near) {
  const size_t k = A.size();
  Eigen::MatrixXd M(3 * k, 3);
  Eigen::VectorXd r(3 * k);
  for (size_t s = 0; s < k; ++s) {  // (R_B - R_A) p = t_A - t_B
    M.block<3, 3>(3 * s, 0) = B[s].q.toRotationMatrix() - A[s].q.toRotationMatrix();
    r.segment<3>(3 * s) = A[s].t - B[s].t;
  }
  const Eigen::VectorXd b = r - M * near;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  // Directions turned by less than a thousandth of the largest turn (or not at all) stay at `near`.
  const double floor = std::max(1e-3 * sigma(0), 1e-9 * std::sqrt(static_cast<double>(k)));
  Vec3 d = Vec3::Zero();
  for (int j = 0; j < 3; ++j)
    if (sigma(j) > floor) d += svd.matrixV().col(j) * (svd.matrixU().col(j).dot(b) / sigma(j));
  const Vec3 p = near + d;
  return {p, std::sqrt((M * p - r).squaredNorm() / static_cast<double>(k))};
}

PartTree buildPartTree(const PartMotions& m, const PartTreeOptions& o) {
  const int parts = m.parts();
  if (parts < 1 || m.times.size() < 2) throw std::invalid_argument("part tree: needs a part and two times");
  const std::vector<std::vector<Rigid>>& motion = m.motion;
  PartTree tree;
  // A joint's cost is symmetric (the point moves alike under both parts), so costs cannot tell
  // which of two parts hangs from the other: the root is the body, the part that moves least
  // of those at least half the largest's size (a learned robot arm's last link held 3441
  // Gaussians against the base's 3432).
  const size_t largest = *std::max_element(m.sizes.begin(), m.sizes.end());
  tree.root = -1;
  for (int p = 0; p < parts; ++p) {
    if (2 * m.sizes[static_cast<size_t>(p)] < largest) continue;
    const bool still = m.movement.size() == m.sizes.size() && tree.root >= 0 &&
                       m.movement[static_cast<size_t>(p)] < m.movement[static_cast<size_t>(tree.root)];
    if (tree.root < 0 || still) tree.root = p;
  }

  // cost[a][b]: hanging b from a.
  std::vector<std::vector<double>> cost(static_cast<size_t>(parts), std::vector<double>(static_cast<size_t>(parts)));
  std::vector<std::vector<Vec3>> pivot(static_cast<size_t>(parts), std::vector<Vec3>(static_cast<size_t>(parts)));
  std::vector<std::vector<double>> order = cost;
  for (int a = 0; a < parts; ++a)
    for (int b = 0; b < parts; ++b) {
      if (a == b) continue;
      const auto [p, rms] = fitJoint(motion[static_cast<size_t>(a)], motion[static_cast<size_t>(b)], m.centroids[static_cast<size_t>(b)]);
      cost[static_cast<size_t>(a)][static_cast<size_t>(b)] = rms / m.translationRange;
      // Joints are where parts touch: a part whose joint sits on its grandparent's axis fits
      // the grandparent as well (a spinning link's child: both costs near 0), and how close
      // the two come breaks that tie. The tree is grown on this; the joint cost stays the cost.
      order[static_cast<size_t>(a)][static_cast<size_t>(b)] =
          cost[static_cast<size_t>(a)][static_cast<size_t>(b)] +
          (m.contact.empty() ? 0.0 : kContactWeight * m.contact[static_cast<size_t>(a)][static_cast<size_t>(b)]);
      pivot[static_cast<size_t>(a)][static_cast<size_t>(b)] = p;
    }
  const double inf = std::numeric_limits<double>::infinity();
  tree.parent.assign(static_cast<size_t>(parts), -1);
  tree.free.assign(static_cast<size_t>(parts), false);
  tree.cost.assign(static_cast<size_t>(parts), 0.0);
  tree.pivot.assign(static_cast<size_t>(parts), Vec3::Zero());
  // The cost is symmetric, so the least-cost tree hanging from the root is the minimum spanning
  // tree: Prim's, grown from the root.
  std::vector<char> attached(static_cast<size_t>(parts), 0);
  std::vector<double> best(static_cast<size_t>(parts), inf);
  attached[static_cast<size_t>(tree.root)] = 1;
  std::vector<int> prim{tree.root};  // the parts in the order they were attached
  for (int b = 0; b < parts; ++b)
    if (b != tree.root) best[static_cast<size_t>(b)] = order[static_cast<size_t>(tree.root)][static_cast<size_t>(b)], tree.parent[static_cast<size_t>(b)] = tree.root;
  for (int added = 1; added < parts; ++added) {
    int next = -1;
    for (int b = 0; b < parts; ++b)
      if (!attached[static_cast<size_t>(b)] && (next < 0 || best[static_cast<size_t>(b)] < best[static_cast<size_t>(next)])) next = b;
    attached[static_cast<size_t>(next)] = 1;
    prim.push_back(next);
    for (int b = 0; b < parts; ++b)
      if (!attached[static_cast<size_t>(b)] && order[static_cast<size_t>(next)][static_cast<size_t>(b)] < best[static_cast<size_t>(b)]) {
        best[static_cast<size_t>(b)] = order[static_cast<size_t>(next)][static_cast<size_t>(b)];
        tree.parent[static_cast<size_t>(b)] = next;
      }
  }
  for (int b = 0; b < parts; ++b) {
    if (b == tree.root) continue;
    const size_t i = static_cast<size_t>(b);
    const size_t a = static_cast<size_t>(tree.parent[i]);
    tree.cost[i] = cost[a][i];
    tree.pivot[i] = pivot[a][i];
    tree.free[i] = tree.cost[i] > o.freeCost;
  }
  // A part no joint fits moves on its own (uc), so its parent cannot be read from a joint:
  // it hangs from the part it moves least against when that part carries most of its motion
  // (what is left against it at most `carried` of what is left against the root: the Lego's
  // shovel under its lifting arm, 0.39), the group its motion belongs to; else from the root
  // (a thrown ball moves against a swinging rod about as much as against the stand, 0.99).
  // Descendants are never candidates.
  auto descends = [&](int x, int from) {
    for (; x >= 0; x = tree.parent[static_cast<size_t>(x)])
      if (x == from) return true;
    return false;
  };
  for (int b : prim) {
    const size_t i = static_cast<size_t>(b);
    if (b == tree.root || !tree.free[i]) continue;
    int carrier = tree.root;
    if (!m.relative.empty()) {
      for (int a = 0; a < parts; ++a)
        if (a != b && !descends(a, b) &&
            m.relative[static_cast<size_t>(a)][i] < m.relative[static_cast<size_t>(carrier)][i])
          carrier = a;
      if (m.relative[static_cast<size_t>(carrier)][i] > o.carried * m.relative[static_cast<size_t>(tree.root)][i])
        carrier = tree.root;
    }
    tree.parent[i] = carrier;
    tree.cost[i] = cost[static_cast<size_t>(carrier)][i];
    tree.pivot[i] = pivot[static_cast<size_t>(carrier)][i];
  }
  return tree;
}

}  // namespace mhg::train
