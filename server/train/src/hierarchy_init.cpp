#include "mhg/train/hierarchy_init.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <limits>

#include "mhg/math/so3.h"

namespace mhg::train {
namespace {

class PartLocalMotion : public LocalMotionModel {
 public:
  explicit PartLocalMotion(const InitialHierarchy& h) : tree_(h.tree), motions_(h.motions) {}

  MotionPrediction predict(int id, const Vec3&, double tau) const override {
    const MotionNode& node = tree_.node(id);
    const Rigid global = motions_.at(id, tau);
    MotionPrediction p;
    // A(y) = P + R (y - P) + T carries y as the rigid L(y) = R y + t when T = t - P + R P.
    if (isIndependent(node.edge)) {
      p.R = global.q;
      p.center = node.canonicalCenter;
      p.T = global.t - p.center + global.q * p.center;
    } else {  // G_n = L o G_parent, about the joint where the parent has carried it
      const Rigid parent = motions_.at(node.parent, tau);
      const Rigid local = global.compose(parent.inverse());
      const Vec3 P = parent.apply(node.canonicalCenter);
      p.R = local.q;
      p.center = node.canonicalCenter;
      p.T = local.t - P + local.q * P;
    }
    return p;
  }

 private:
  MotionTree tree_;
  PartMotions motions_;
};

// The RMS over the sampled times of the angle of two parts' relative rotation q_a(t)^-1 q_b(t).
double rmsAngle(const std::vector<Rigid>& a, const std::vector<Rigid>& b) {
  double sum = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    const double x = so3::angleBetween(a[k].q, b[k].q);
    sum += x * x;
  }
  return std::sqrt(sum / static_cast<double>(std::max<size_t>(a.size(), 1)));
}

}  // namespace

std::vector<int> joinStillParts(const PartMotions& m, const PartTree& t, double angleLimit, double jointLimit,
                                  int* parts, std::vector<std::string>* log) {
  const int n = m.parts();
  std::vector<int> rep(static_cast<size_t>(n));
  std::iota(rep.begin(), rep.end(), 0);
  auto find = [&](int p) {
    while (rep[static_cast<size_t>(p)] != p) p = rep[static_cast<size_t>(p)];
    return p;
  };
  for (;;) {
    int child = -1;
    double bestAngle = angleLimit;
    for (int c = 0; c < n; ++c) {
      if (c == t.root || find(c) != c) continue;
      // Against the part it was found to hang from: refitting a grown group to its average
      // motion moves it away from the segments still to join (robot_arm seeds 2-3: mIoU 0.85
      // against 0.95 and 0.91).
      const double angle = rmsAngle(m.motion[static_cast<size_t>(c)], m.motion[static_cast<size_t>(t.parent[static_cast<size_t>(c)])]);
      if (angle < bestAngle && t.cost[static_cast<size_t>(c)] < jointLimit) bestAngle = angle, child = c;
    }
    if (child < 0) break;
    const int into = find(t.parent[static_cast<size_t>(child)]);
    rep[static_cast<size_t>(child)] = into;
    if (log) {
      char line[160];
      std::snprintf(line, sizeof line, "part %d joins part %d: rotation against it %.4f rad RMS, joint %.5f T", child, into,
                    bestAngle, t.cost[static_cast<size_t>(child)]);
      log->push_back(line);
    }
  }
  std::vector<int> compact(static_cast<size_t>(n), -1);
  *parts = 0;
  for (int p = 0; p < n; ++p)
    if (find(p) == p) compact[static_cast<size_t>(p)] = (*parts)++;
  std::vector<int> labels(m.labels.size());
  for (size_t i = 0; i < labels.size(); ++i) labels[i] = compact[static_cast<size_t>(find(m.labels[i]))];
  return labels;
}


EdgeType edgeFor(double jointCost, double residual, const HierarchyInitOptions& o) {
  if (jointCost > o.tree.freeCost) return EdgeType::Unconstrained;
  return residual > o.nonRigidResidual || jointCost > o.driftCost ? EdgeType::NonRigid : EdgeType::Rigid;
}

InitialHierarchy initHierarchy(const DeformationSource& source, const HierarchyInitOptions& o) {
  return initHierarchy(source, o, findRigidParts(source, o.parts));
}

InitialHierarchy initHierarchy(const DeformationSource& source, const HierarchyInitOptions& o, RigidParts rp) {
  const GaussianCloud& c = source.canonical();
  // Too few Gaussians for a part of three, or none claimed: one node holds everything.
  std::vector<size_t> count(static_cast<size_t>(std::max(rp.parts, 0)), 0);
  for (int l : rp.labels)
    if (l >= 0) ++count[static_cast<size_t>(l)];
  if (rp.parts < 1 || *std::min_element(count.begin(), count.end()) < 3) {
    rp.parts = 1;
    std::fill(rp.labels.begin(), rp.labels.end(), 0);
  }
  InitialHierarchy h;
  h.explained = rp.explained;
  PartMotions byPart = fitPartMotions(source, rp.labels, rp.parts, o.parts.times, rp.translationRange);
  h.partTree = buildPartTree(byPart, o.tree);
  int merged = byPart.parts();
  const std::vector<int> labels =
      joinStillParts(byPart, h.partTree, o.stillRotation, o.stillJoint, &merged, &h.merges);
  if (merged < byPart.parts()) {
    byPart = fitPartMotions(source, labels, merged, o.parts.times, rp.translationRange);
    h.partTree = buildPartTree(byPart, o.tree);
  }
  const PartTree& pt = h.partTree;
  const int parts = byPart.parts();

  // Nodes in breadth-first order from the root: ids are layers, then parts.
  std::vector<int> order{pt.root};
  h.nodeOfPart.assign(static_cast<size_t>(parts), -1);
  h.nodeOfPart[static_cast<size_t>(pt.root)] = 0;
  for (size_t k = 0; k < order.size(); ++k)
    for (int p = 0; p < parts; ++p)
      if (pt.parent[static_cast<size_t>(p)] == order[k]) {
        h.nodeOfPart[static_cast<size_t>(p)] = static_cast<int>(order.size());
        order.push_back(p);
      }

  Vec3 lo, hi;
  c.bounds(&lo, &hi);
  std::vector<MotionNode> nodes;
  h.motions = byPart;
  for (size_t id = 0; id < order.size(); ++id) {
    const size_t p = static_cast<size_t>(order[id]);
    MotionNode n;
    n.id = static_cast<int>(id);
    n.gaussians = byPart.sizes[p];
    n.anchor = byPart.centroids[p];
    n.color = nodeColor(n.id);
    if (static_cast<int>(p) == pt.root) {
      n.name = "root";
      n.canonicalCenter = n.anchor;
    } else {
      n.parent = h.nodeOfPart[static_cast<size_t>(pt.parent[p])];
      n.layer = nodes[static_cast<size_t>(n.parent)].layer + 1;
      n.name = "node" + std::to_string(id);
      n.edge = pt.free[p] ? EdgeType::Unconstrained : edgeFor(pt.cost[p], byPart.residual[p], o);
      n.canonicalCenter = n.edge == EdgeType::Unconstrained ? n.anchor : pt.pivot[p];
    }
    nodes.push_back(n);
    h.motions.motion[id] = byPart.motion[p];
    h.motions.residual[id] = byPart.residual[p];
    h.motions.sizes[id] = byPart.sizes[p];
    h.motions.centroids[id] = byPart.centroids[p];
  }
  h.tree = MotionTree(std::move(nodes));
  h.nodeOf.resize(c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    h.nodeOf[i] = h.nodeOfPart[static_cast<size_t>(byPart.labels[i])];
    h.motions.labels[i] = h.nodeOf[i];
  }
  h.ranges.position = c.size() ? (hi - lo).norm() : 1.0;
  h.ranges.translation = std::max(rp.translationRange, 1e-6);
  return h;
}

std::shared_ptr<const LocalMotionModel> partLocalMotion(const InitialHierarchy& h) {
  return std::make_shared<PartLocalMotion>(h);
}

MovingSubtree movingSubtree(const DeformationSource& source, const MotionTree& tree, const std::vector<int32_t>& nodeOf,
                            double size, int times, double share) {
  const GaussianCloud& c = source.canonical();
  MovingSubtree r;
  r.threshold = share * size;
  std::vector<double> most(c.size(), 0.0);
  for (int k = 0; k < times; ++k) {
    const DeformedState at = source.at(times > 1 ? static_cast<double>(k) / (times - 1) : 0.0);
    for (size_t i = 0; i < c.size(); ++i) most[i] = std::max(most[i], static_cast<double>((at.positions[i] - c.position(i)).norm()));
  }
  // Per node, the moving and still Gaussians of its subtree.
  std::vector<size_t> moving(static_cast<size_t>(tree.size()), 0), still(static_cast<size_t>(tree.size()), 0);
  for (size_t i = 0; i < c.size(); ++i) {
    const bool moves = most[i] > r.threshold;
    (moves ? r.moving : r.still)++;
    for (int n = nodeOf[i]; n >= 0; n = tree.node(n).parent) (moves ? moving : still)[static_cast<size_t>(n)]++;
  }
  double best = -2;
  for (int n = 1; n < tree.size() && r.moving > 0; ++n) {
    const double m = static_cast<double>(moving[static_cast<size_t>(n)]) / static_cast<double>(r.moving);
    const double s = r.still ? static_cast<double>(still[static_cast<size_t>(n)]) / static_cast<double>(r.still) : 0.0;
    if (m - s > best) best = m - s, r.node = n, r.movingShare = m, r.stillShare = s;
  }
  return r;
}

}  // namespace mhg::train
