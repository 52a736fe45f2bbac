#include "mhg/networks/hierarchy_motion.h"

#include <cmath>

namespace mhg::networks {

namespace {

torch::Tensor indexTensor(const std::vector<int64_t>& v) {
  return torch::from_blob(const_cast<int64_t*>(v.data()), {static_cast<int64_t>(v.size())}, torch::kInt64).clone();
}

// Which points each node's network is evaluated at, and for a dependent node where each of
// them sits among its parent's points (the parent's motion there is what moves them).
struct Evaluations {
  std::vector<std::vector<int64_t>> points;  // per node, rows of the point set
  std::vector<torch::Tensor> inParent;       // per dependent node, rows of the parent's list
};

// Per Gaussian: a node evaluates at its own Gaussians and at those of every node its rc/nc
// children's chains reach (they are moved by it); a uc child starts a chain of its own.
Evaluations perGaussian(const MotionTree& tree, const std::vector<int64_t>& nodeOf) {
  Evaluations e;
  const int n = tree.size();
  e.points.resize(n);
  for (size_t i = 0; i < nodeOf.size(); ++i) e.points[nodeOf[i]].push_back(static_cast<int64_t>(i));
  const std::vector<int>& order = tree.topologicalOrder();
  for (auto it = order.rbegin(); it != order.rend(); ++it) {  // children before parents
    const MotionNode& node = tree.node(*it);
    if (isIndependent(node.edge)) continue;
    std::vector<int64_t>& up = e.points[node.parent];
    up.insert(up.end(), e.points[*it].begin(), e.points[*it].end());
  }
  e.inParent.resize(n);
  std::vector<int64_t> where(nodeOf.size());
  for (int id : order) {
    const MotionNode& node = tree.node(id);
    if (!isIndependent(node.edge)) {
      const std::vector<int64_t>& parent = e.points[node.parent];
      for (size_t r = 0; r < parent.size(); ++r) where[parent[r]] = static_cast<int64_t>(r);
      std::vector<int64_t> rows(e.points[id].size());
      for (size_t r = 0; r < rows.size(); ++r) rows[r] = where[e.points[id][r]];
      e.inParent[id] = indexTensor(rows);
    }
  }
  return e;
}

// Per node: each network at its node's anchor only (point k is node k's anchor).
Evaluations perNode(const MotionTree& tree) {
  Evaluations e;
  e.points.resize(tree.size());
  e.inParent.resize(tree.size());
  for (int id = 0; id < tree.size(); ++id) {
    e.points[id] = {id};
    if (!isIndependent(tree.node(id).edge)) e.inParent[id] = torch::zeros({1}, torch::kInt64);
  }
  return e;
}

// Eq. 1-3 node by node, parents first: the local motion <R, P, T> each network predicts at
// its points, composed with the parent's motion there for rc/nc (P = parent(P_C) [+ dP]).
std::vector<RigidBatch> compose(NetworkStack& stack, const InputNormalization& norm, const MotionTree& tree,
                                const torch::Tensor& points, const Evaluations& e, double tau) {
  std::vector<RigidBatch> g(tree.size());
  for (int id : tree.topologicalOrder()) {
    const MotionNode& node = tree.node(id);
    if (e.points[id].empty()) continue;
    const torch::Tensor x = points.index_select(0, indexTensor(e.points[id]));
    const bool independent = isIndependent(node.edge);
    RigidBatch parent;
    if (!independent) {
      parent.q = g[node.parent].q.index_select(0, e.inParent[id]);
      parent.t = g[node.parent].t.index_select(0, e.inParent[id]);
    }
    const torch::Tensor input = independent ? x : parent.apply(x);
    const PredictionBatch p =
        decodeOutputs(norm, stack->forwardNode(id, encodeInputs(stack->config(), norm, input, tau)));
    torch::Tensor P = independent ? p.center : parent.apply(p.center);
    if (node.edge == EdgeType::NonRigid) P = P + p.dP;
    const torch::Tensor localT = P - quatRotate(p.R, P) + p.T;  // A(y) = P + R (y - P) + T
    if (independent) {
      g[id] = {p.R, localT};
    } else {
      g[id] = {quatMultiply(p.R, parent.q), quatRotate(p.R, parent.t) + localT};
    }
  }
  return g;
}

}  // namespace

torch::Tensor RigidBatch::apply(const torch::Tensor& x) const { return quatRotate(q, x) + t; }

torch::Tensor quatMultiply(const torch::Tensor& a, const torch::Tensor& b) {
  const auto aw = a.select(1, 0), ax = a.select(1, 1), ay = a.select(1, 2), az = a.select(1, 3);
  const auto bw = b.select(1, 0), bx = b.select(1, 1), by = b.select(1, 2), bz = b.select(1, 3);
  return torch::stack({aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                       aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw},
                      1);
}

torch::Tensor quatRotate(const torch::Tensor& q, const torch::Tensor& v) {
  const torch::Tensor w = q.narrow(1, 0, 1), u = q.narrow(1, 1, 3);
  const torch::Tensor c = 2 * torch::cross(u, v, 1);
  return v + w * c + torch::cross(u, c, 1);
}

torch::Tensor quatExp(const torch::Tensor& w) {
  const torch::Tensor theta2 = (w * w).sum(1, true);
  const torch::Tensor small = theta2 < 1e-8;
  // The series where sin(theta/2)/theta loses precision; a safe theta keeps its gradient finite.
  const torch::Tensor theta = torch::where(small, torch::ones_like(theta2), theta2).sqrt();
  const torch::Tensor k = torch::where(small, 0.5 - theta2 / 48, torch::sin(0.5 * theta) / theta);
  const torch::Tensor c = torch::where(small, 1 - theta2 / 8, torch::cos(0.5 * theta));
  return torch::cat({c, k * w}, 1);
}

torch::Tensor encodeInputs(const NetworkConfig& config, const InputNormalization& norm, const torch::Tensor& x,
                           double tau) {
  const torch::Tensor center = torch::tensor({norm.center.x(), norm.center.y(), norm.center.z()}, x.options());
  const torch::Tensor u = (x - center) / norm.scale;
  std::vector<torch::Tensor> parts{u};
  for (int b = 0; b < config.positionBands; ++b) {
    const torch::Tensor f = u * static_cast<float>(std::ldexp(1.0, b));
    parts.push_back(torch::sin(f));
    parts.push_back(torch::cos(f));
  }
  std::vector<double> time{tau};
  for (int b = 0; b < config.timeBands; ++b) {
    const double f = std::ldexp(1.0, b);
    time.push_back(std::sin(f * tau));
    time.push_back(std::cos(f * tau));
  }
  parts.push_back(torch::tensor(time, x.options()).unsqueeze(0).expand({x.size(0), static_cast<int64_t>(time.size())}));
  return torch::cat(parts, 1);
}

PredictionBatch decodeOutputs(const InputNormalization& norm, const torch::Tensor& o) {
  const double s = norm.scale;
  const torch::Tensor center = torch::tensor({norm.center.x(), norm.center.y(), norm.center.z()}, o.options());
  return {quatExp(o.narrow(1, 0, 3)), center + s * o.narrow(1, 3, 3), s * o.narrow(1, 6, 3), s * o.narrow(1, 9, 3)};
}

namespace {

// Every node's global motion at its anchor, one row per node.
std::vector<RigidBatch> anchorMotion(NetworkStack& stack, const InputNormalization& norm, const MotionTree& tree,
                                     const torch::ScalarType type, double tau) {
  std::vector<double> anchors;
  for (const MotionNode& n : tree.nodes())
    for (int a = 0; a < 3; ++a) anchors.push_back(n.anchor[a]);
  const torch::Tensor points = torch::tensor(anchors).reshape({tree.size(), 3}).to(type);
  return compose(stack, norm, tree, points, perNode(tree), tau);
}

}  // namespace

LocalBatch localMotion(NetworkStack& stack, const InputNormalization& norm, const MotionTree& tree,
                       const torch::Tensor& nodeOf, const torch::Tensor& points, double tau) {
  const torch::Tensor ids = nodeOf.to(torch::kInt64).contiguous();
  const std::vector<int64_t> of(ids.data_ptr<int64_t>(), ids.data_ptr<int64_t>() + ids.numel());
  const std::vector<RigidBatch> g = anchorMotion(stack, norm, tree, points.scalar_type(), tau);
  const int64_t b = points.size(0);
  LocalBatch out{torch::empty({b, 3}, points.options()), torch::empty({b, 3}, points.options()),
                 torch::empty({b, 3}, points.options())};
  std::vector<std::vector<int64_t>> rowsOf(static_cast<size_t>(tree.size()));
  for (int64_t i = 0; i < b; ++i) rowsOf[static_cast<size_t>(of[static_cast<size_t>(i)])].push_back(i);
  for (int id = 0; id < tree.size(); ++id) {
    if (rowsOf[id].empty()) continue;
    const MotionNode& node = tree.node(id);
    const torch::Tensor rows = indexTensor(rowsOf[id]);
    torch::Tensor x = points.index_select(0, rows);
    if (!isIndependent(node.edge)) {
      const RigidBatch& parent = g[node.parent];
      x = RigidBatch{parent.q.expand({x.size(0), 4}), parent.t.expand({x.size(0), 3})}.apply(x);
    }
    const torch::Tensor o = stack->forwardNode(id, encodeInputs(stack->config(), norm, x, tau));
    const PredictionBatch p = decodeOutputs(norm, o);
    out.rotation = out.rotation.index_copy(0, rows, o.narrow(1, 0, 3));
    out.center = out.center.index_copy(0, rows, p.center);
    out.translation = out.translation.index_copy(0, rows, p.T);
  }
  return out;
}

RigidBatch hierarchyMotion(NetworkStack& stack, const InputNormalization& norm, const MotionTree& tree,
                           const torch::Tensor& nodeOf, const torch::Tensor& canonical, double tau, MotionMode mode) {
  const torch::Tensor ids = nodeOf.to(torch::kInt64).contiguous();
  const std::vector<int64_t> of(ids.data_ptr<int64_t>(), ids.data_ptr<int64_t>() + ids.numel());
  if (mode == MotionMode::PerNode) {
    const std::vector<RigidBatch> g = anchorMotion(stack, norm, tree, canonical.scalar_type(), tau);
    std::vector<torch::Tensor> q, t;
    for (const RigidBatch& r : g) q.push_back(r.q), t.push_back(r.t);
    return {torch::cat(q).index_select(0, ids), torch::cat(t).index_select(0, ids)};
  }
  const Evaluations e = perGaussian(tree, of);
  const std::vector<RigidBatch> g = compose(stack, norm, tree, canonical, e, tau);
  // A Gaussian's motion is its own node's, found among that node's points (its own come first).
  torch::Tensor q = torch::empty({ids.size(0), 4}, canonical.options()), t = torch::empty({ids.size(0), 3}, canonical.options());
  std::vector<torch::Tensor> qs, ts, rows;
  for (int id = 0; id < tree.size(); ++id) {
    std::vector<int64_t> own;
    for (int64_t i : e.points[id])
      if (of[i] == id) own.push_back(i);
    if (own.empty()) continue;
    qs.push_back(g[id].q.narrow(0, 0, static_cast<int64_t>(own.size())));
    ts.push_back(g[id].t.narrow(0, 0, static_cast<int64_t>(own.size())));
    rows.push_back(indexTensor(own));
  }
  if (rows.empty()) return {q, t};
  const torch::Tensor r = torch::cat(rows);
  return {q.index_copy(0, r, torch::cat(qs)), t.index_copy(0, r, torch::cat(ts))};
}

}  // namespace mhg::networks
