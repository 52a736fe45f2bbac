#include "mhg/train/refinement.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "mhg/train/part_motion.h"
#include "mhg/train/part_tree.h"

namespace mhg::train {

Trajectories Trajectories::sample(const DeformationSource& source, int times, double translationRange) {
  Trajectories t;
  const GaussianCloud& c = source.canonical();
  t.translationRange = std::max(translationRange, 1e-9);
  t.canonical.resize(c.size());
  for (size_t i = 0; i < c.size(); ++i) t.canonical[i] = c.position(i).cast<double>();
  times = std::max(times, 2);
  for (int k = 0; k < times; ++k) {
    t.times.push_back(static_cast<double>(k) / (times - 1));
    t.at.push_back(source.at(t.times.back()).positions);
    if (t.at.back().size() != c.size()) throw std::runtime_error("refinement: the source answered another Gaussian count");
  }
  return t;
}

namespace {

using Motion = std::vector<Rigid>;  // per sampled time

struct WorkNode {
  int parent = -1;
  EdgeType edge = EdgeType::Root;
  std::vector<size_t> members;
  Motion motion;
  Vec3 centroid = Vec3::Zero();
  int networkFrom = -1;
  int maskPart = 0;  // RefineOptions::maskPart
  bool alive = true;
  bool touched = false;  // its Gaussians or its parent changed
  bool splitOff = false;  // made by a split this round
  std::string name;
};

// The hierarchy being refined: nodes keep their ids until the end (dead ones stay, unlinked).
class Work {
 public:
  Work(const Trajectories& t, const MotionTree& tree, const std::vector<int32_t>& nodeOf) : t_(t) {
    if (nodeOf.size() != t.size()) throw std::invalid_argument("refinement: nodeOf and the trajectories differ in size");
    for (const MotionNode& m : tree.nodes()) {
      WorkNode n;
      n.parent = m.parent;
      n.edge = m.edge;
      n.networkFrom = m.id;
      n.name = m.name;
      nodes_.push_back(n);
    }
    for (size_t i = 0; i < nodeOf.size(); ++i) {
      if (!tree.contains(nodeOf[i])) throw std::invalid_argument("refinement: a Gaussian names no node of the tree");
      nodes_[static_cast<size_t>(nodeOf[i])].members.push_back(i);
    }
    for (WorkNode& n : nodes_) refit(n);
  }

  std::vector<WorkNode>& nodes() { return nodes_; }
  WorkNode& node(int id) { return nodes_[static_cast<size_t>(id)]; }
  double T() const { return t_.translationRange; }

  std::vector<int> children(int id) const {
    std::vector<int> c;
    for (size_t k = 0; k < nodes_.size(); ++k)
      if (nodes_[k].alive && nodes_[k].parent == id) c.push_back(static_cast<int>(k));
    return c;
  }
  int depth(int id) const {
    int d = 0;
    for (int n = nodes_[static_cast<size_t>(id)].parent; n >= 0; n = nodes_[static_cast<size_t>(n)].parent) ++d;
    return d;
  }

  // The Kabsch fit per sampled time of the node's Gaussians (identity while it has fewer than 3).
  Motion fit(const std::vector<size_t>& m) const {
    Motion out(t_.times.size());
    if (m.size() < 3) return out;
    Vec3 a = Vec3::Zero();
    for (size_t i : m) a += t_.canonical[i];
    a /= static_cast<double>(m.size());
    for (size_t k = 0; k < t_.times.size(); ++k) {
      Vec3 b = Vec3::Zero();
      for (size_t i : m) b += t_.at[k][i].cast<double>();
      b /= static_cast<double>(m.size());
      Mat3 H = Mat3::Zero();
      for (size_t i : m) H += (t_.canonical[i] - a) * (t_.at[k][i].cast<double>() - b).transpose();
      out[k] = kabsch(H, a, b);
    }
    return out;
  }
  void refit(WorkNode& n) const {
    n.motion = fit(n.members);
    n.centroid = Vec3::Zero();
    for (size_t i : n.members) n.centroid += t_.canonical[i];
    if (!n.members.empty()) n.centroid /= static_cast<double>(n.members.size());
  }

  // RMS over times of |M(t) x_i - x_i(t)|, T units.
  double residual(size_t i, const Motion& m) const {
    double s = 0;
    for (size_t k = 0; k < m.size(); ++k) s += (m[k].apply(t_.canonical[i]) - t_.at[k][i].cast<double>()).squaredNorm();
    return std::sqrt(s / static_cast<double>(m.size())) / T();
  }
  double residual(const std::vector<size_t>& members, const Motion& m) const {
    double s = 0;
    for (size_t i : members) s += std::pow(residual(i, m), 2);
    return members.empty() ? 0.0 : std::sqrt(s / static_cast<double>(members.size()));
  }

  void absorb(int into, int from) {  // `from`'s Gaussians and children go to `into`
    WorkNode& a = node(into);
    WorkNode& b = node(from);
    a.members.insert(a.members.end(), b.members.begin(), b.members.end());
    a.touched = true;
    if (a.maskPart == 0) a.maskPart = b.maskPart;
    b.members.clear();
    b.alive = false;
    for (WorkNode& n : nodes_)
      if (n.alive && n.parent == from) n.parent = into, n.touched = true;
    refit(a);
  }

 private:
  const Trajectories& t_;
  std::vector<WorkNode> nodes_;
};

bool mayMerge(Work& w, int a, int b) {
  const WorkNode &x = w.node(a), &y = w.node(b);
  if (x.edge == EdgeType::Root || y.edge == EdgeType::Root) return false;
  if (x.maskPart && y.maskPart && x.maskPart != y.maskPart) return false;  // the masks say two parts
  const bool ucA = x.edge == EdgeType::Unconstrained, ucB = y.edge == EdgeType::Unconstrained;
  if (!ucA && !ucB) return x.parent == y.parent;
  return ucA && ucB && w.depth(a) == w.depth(b);
}

std::vector<size_t> joined(const std::vector<size_t>& a, const std::vector<size_t>& b) {
  std::vector<size_t> m = a;
  m.insert(m.end(), b.begin(), b.end());
  return m;
}

void removeTiny(Work& w, const RefineOptions& o, std::vector<RefineOperation>* ops) {
  for (size_t id = 1; id < w.nodes().size(); ++id) {
    WorkNode& n = w.nodes()[id];
    if (!n.alive || n.parent < 0 || n.members.size() >= o.minGaussians) continue;
    ops->push_back({"remove", static_cast<int>(id), n.parent, n.members.size(), static_cast<double>(n.members.size()),
                    static_cast<double>(o.minGaussians), "too few Gaussians for a rigid motion"});
    w.absorb(n.parent, static_cast<int>(id));
  }
}

// How much worse one rigid motion carries two nodes than their own motions do: (residual of
// the union under its fit + floor) / (its Gaussians' residual under their own nodes' motions
// + floor) - 1.
double mergeCost(const Work& w, const WorkNode& a, const WorkNode& b, double floor) {
  const std::vector<size_t> both = joined(a.members, b.members);
  const double own = std::sqrt((std::pow(w.residual(a.members, a.motion), 2) * static_cast<double>(a.members.size()) +
                                std::pow(w.residual(b.members, b.motion), 2) * static_cast<double>(b.members.size())) /
                               static_cast<double>(both.size()));
  return (w.residual(both, w.fit(both)) + floor) / (own + floor) - 1;
}

void mergeNodes(Work& w, const RefineOptions& o, std::vector<RefineOperation>* ops) {
  for (;;) {
    double best = std::numeric_limits<double>::infinity();
    int ba = -1, bb = -1;
    const int count = static_cast<int>(w.nodes().size());
    for (int a = 0; a < count; ++a)
      for (int b = a + 1; b < count; ++b) {
        if (!w.node(a).alive || !w.node(b).alive || !mayMerge(w, a, b)) continue;
        const double c = mergeCost(w, w.node(a), w.node(b), o.floor);
        if (c < best) best = c, ba = a, bb = b;
      }
    if (ba < 0 || best >= o.merge) return;
    if (w.node(ba).members.size() < w.node(bb).members.size()) std::swap(ba, bb);  // smaller into larger
    ops->push_back({"merge", bb, ba, w.node(bb).members.size(), best, o.merge,
                    "one rigid motion carries both about as well as their own"});
    w.absorb(ba, bb);
  }
}

// The largest angle over the sampled times between two motions' rotations.
double largestTurn(const Motion& a, const Motion& b) {
  double most = 0;
  for (size_t k = 0; k < a.size(); ++k) most = std::max(most, a[k].q.angularDistance(b[k].q));
  return most;
}

void removeStill(Work& w, const RefineOptions& o, std::vector<RefineOperation>* ops) {
  constexpr double kTurn = 6.283185307179586;  // the rotation range
  for (;;) {
    double best = std::numeric_limits<double>::infinity();
    int still = -1;
    for (size_t id = 0; id < w.nodes().size(); ++id) {
      const WorkNode& n = w.nodes()[id];
      if (!n.alive || n.parent < 0) continue;
      const int parentPart = w.node(n.parent).maskPart;
      if (n.maskPart && parentPart && n.maskPart != parentPart) continue;  // the masks say two parts
      // Still: its parent's motion carries its Gaussians, and it never turns against it.
      const Motion& parent = w.node(n.parent).motion;
      const double carried = w.residual(n.members, parent), turn = largestTurn(n.motion, parent) / kTurn;
      const double v = std::max(carried, turn);
      if (v < best) best = v, still = static_cast<int>(id);
    }
    if (still < 0 || best >= o.remove) return;
    const int parent = w.node(still).parent;
    ops->push_back({"remove", still, parent, w.node(still).members.size(), best, o.remove,
                    "its parent's motion carries it (residual in T, largest turn in 2 pi)"});
    // The two move alike; the node keeps its parent's place and the larger one's network.
    if (w.node(still).members.size() > w.node(parent).members.size()) w.node(parent).networkFrom = w.node(still).networkFrom;
    w.absorb(parent, still);
  }
}

struct Split {
  std::vector<size_t> a, b;
  Motion ma, mb;
  double whole = 0, halves = 0;
};

// The worst-carried Gaussian's canonical neighbourhood against the rest, then each Gaussian to
// the half whose motion carries it better, refitted, until nothing moves.
bool bestSplit(const Work& w, const WorkNode& n, const RefineOptions& o, const Trajectories& t, Split* s) {
  const std::vector<size_t>& m = n.members;
  if (m.size() < 2 * o.minGaussians || m.size() < 8) return false;
  std::vector<double> res(m.size());
  double sum = 0;
  for (size_t j = 0; j < m.size(); ++j) res[j] = w.residual(m[j], n.motion), sum += res[j] * res[j];
  s->whole = std::sqrt(sum / static_cast<double>(m.size()));
  const size_t worst = m[static_cast<size_t>(std::max_element(res.begin(), res.end()) - res.begin())];
  std::vector<size_t> order(m.size());
  std::iota(order.begin(), order.end(), 0);
  const size_t seed = std::max(o.minGaussians, m.size() / 10);
  std::nth_element(order.begin(), order.begin() + static_cast<long>(seed), order.end(), [&](size_t x, size_t y) {
    return (t.canonical[m[x]] - t.canonical[worst]).squaredNorm() < (t.canonical[m[y]] - t.canonical[worst]).squaredNorm();
  });
  std::vector<char> inA(m.size(), 0);
  for (size_t j = 0; j < seed; ++j) inA[order[j]] = 1;
  for (int iteration = 0; iteration < 12; ++iteration) {
    s->a.clear();
    s->b.clear();
    for (size_t j = 0; j < m.size(); ++j) (inA[j] ? s->a : s->b).push_back(m[j]);
    if (s->a.size() < o.minGaussians || s->b.size() < o.minGaussians) return false;
    s->ma = w.fit(s->a);
    s->mb = w.fit(s->b);
    bool changed = false;
    for (size_t j = 0; j < m.size(); ++j) {
      const char a = w.residual(m[j], s->ma) < w.residual(m[j], s->mb) ? 1 : 0;
      changed |= a != inA[j];
      inA[j] = a;
    }
    if (!changed) break;
  }
  double halves = 0;
  for (size_t i : s->a) halves += std::pow(w.residual(i, s->ma), 2);
  for (size_t i : s->b) halves += std::pow(w.residual(i, s->mb), 2);
  s->halves = std::sqrt(halves / static_cast<double>(m.size()));
  return true;
}

void splitNodes(Work& w, const RefineOptions& o, const Trajectories& t, std::vector<RefineOperation>* ops) {
  // New nodes are tried too: a node holding three parts splits twice. A round at most doubles
  // the nodes, whatever the source's noise.
  const size_t most = 2 * w.nodes().size();
  for (size_t id = 0; id < w.nodes().size() && w.nodes().size() < most; ++id) {
    if (!w.nodes()[id].alive) continue;
    Split s;
    if (!bestSplit(w, w.nodes()[id], o, t, &s)) continue;
    const double ratio = (s.whole + o.floor) / (s.halves + o.floor);
    if (ratio <= o.split) continue;
    WorkNode& n = w.nodes()[id];
    const bool uc = n.edge == EdgeType::Unconstrained;
    // The half that stays: for a uc node the larger; otherwise the one nearer the parent's motion.
    bool keepA = s.a.size() >= s.b.size();
    if (!uc && n.parent >= 0) {
      const Motion& pm = w.node(n.parent).motion;
      keepA = w.residual(s.a, pm) <= w.residual(s.b, pm);
    }
    WorkNode added;
    added.networkFrom = n.networkFrom;
    added.maskPart = n.maskPart;
    added.splitOff = true;
    added.members = keepA ? s.b : s.a;
    added.motion = keepA ? s.mb : s.ma;
    added.name = n.name + "." + std::to_string(ops->size());
    n.members = keepA ? s.a : s.b;
    n.motion = keepA ? s.ma : s.mb;
    n.touched = added.touched = true;
    if (uc) {
      added.parent = n.parent;
      added.edge = EdgeType::Unconstrained;
    } else {
      added.parent = static_cast<int>(id);
      added.edge = EdgeType::NonRigid;
    }
    char detail[160];
    std::snprintf(detail, sizeof detail, "residual %.4f T against %.4f T for the halves", s.whole, s.halves);
    ops->push_back({"split", static_cast<int>(id), -1, added.members.size(), ratio, o.split,
                    std::string(uc ? "to a uc sibling: " : "to an nc child: ") + detail});
    w.refit(n);
    w.nodes().push_back(added);
    const int newId = static_cast<int>(w.nodes().size() - 1);
    w.refit(w.nodes().back());
    // The node's children hang from the half whose motion carries their joint best.
    for (size_t c = 0; c < w.nodes().size(); ++c) {
      WorkNode& ch = w.nodes()[c];
      if (!ch.alive || ch.parent != static_cast<int>(id) || static_cast<int>(c) == newId) continue;
      const double stay = fitJoint(w.node(static_cast<int>(id)).motion, ch.motion, ch.centroid).second;
      const double move = fitJoint(w.node(newId).motion, ch.motion, ch.centroid).second;
      if (move < stay) ch.parent = newId, ch.touched = true;
    }
  }
}

void reassignGaussians(Work& w, const RefineOptions& o, std::vector<RefineOperation>* ops) {
  for (int pass = 0; pass < o.passes; ++pass) {
    struct Move { size_t gaussian; int from, to; double own, there; };
    std::vector<Move> moves;
    for (size_t id = 0; id < w.nodes().size(); ++id) {
      const WorkNode& n = w.nodes()[id];
      if (!n.alive || n.members.size() <= o.minGaussians) continue;
      std::vector<int> candidates = w.children(static_cast<int>(id));
      if (n.parent >= 0) candidates.push_back(n.parent);
      for (size_t c = 0; c < w.nodes().size(); ++c) {
        const WorkNode& m = w.nodes()[c];
        if (c == id || !m.alive || m.parent < 0) continue;
        const bool peer = n.edge == EdgeType::Unconstrained
                              ? m.edge == EdgeType::Unconstrained && w.depth(static_cast<int>(c)) == w.depth(static_cast<int>(id))
                              : n.edge != EdgeType::Root && m.edge != EdgeType::Unconstrained && m.parent == n.parent;
        if (peer) candidates.push_back(static_cast<int>(c));
      }
      if (candidates.empty()) continue;
      std::vector<std::pair<double, size_t>> worst;
      double spread = 0;  // the node's own RMS residual: what a part that bends leaves anyway
      for (size_t i : n.members) worst.push_back({w.residual(i, n.motion), i}), spread += worst.back().first * worst.back().first;
      spread = std::sqrt(spread / static_cast<double>(n.members.size()));
      const size_t k = std::min(n.members.size() - o.minGaussians,
                                static_cast<size_t>(std::ceil(o.outliers * static_cast<double>(n.members.size()))));
      std::partial_sort(worst.begin(), worst.begin() + static_cast<long>(k), worst.end(), std::greater<>());
      for (size_t j = 0; j < k; ++j) {
        const auto [own, i] = worst[j];
        double there = std::numeric_limits<double>::infinity();
        int to = -1;
        for (int c : candidates) {
          const double r = w.residual(i, w.node(c).motion);
          if (r < there) there = r, to = c;
        }
        if (to >= 0 && own > (1 + o.reassign) * there && own - there > o.floor + spread)
          moves.push_back({i, static_cast<int>(id), to, own, there});
      }
    }
    if (moves.empty()) return;
    // One operation per (from, to), with the mean residuals.
    std::sort(moves.begin(), moves.end(), [](const Move& a, const Move& b) { return std::tie(a.from, a.to) < std::tie(b.from, b.to); });
    std::vector<std::vector<char>> leaving(w.nodes().size());
    for (size_t j = 0; j < moves.size();) {
      size_t e = j;
      double own = 0, there = 0;
      while (e < moves.size() && moves[e].from == moves[j].from && moves[e].to == moves[j].to)
        own += moves[e].own, there += moves[e].there, ++e;
      const double n = static_cast<double>(e - j);
      char detail[128];
      std::snprintf(detail, sizeof detail, "pass %d: mean residual %.4f T in its node, %.4f T in the target", pass + 1,
                    own / n, there / n);
      ops->push_back({"reassign", moves[j].from, moves[j].to, e - j, own / std::max(there, 1e-12) - 1, o.reassign, detail});
      j = e;
    }
    std::vector<std::vector<size_t>> gone(w.nodes().size());
    for (const Move& m : moves) {
      gone[static_cast<size_t>(m.from)].push_back(m.gaussian);
      w.node(m.to).members.push_back(m.gaussian);
      w.node(m.from).touched = w.node(m.to).touched = true;
    }
    for (size_t id = 0; id < w.nodes().size(); ++id) {
      if (gone[id].empty()) continue;
      std::sort(gone[id].begin(), gone[id].end());
      std::vector<size_t>& m = w.nodes()[id].members;
      m.erase(std::remove_if(m.begin(), m.end(), [&](size_t i) { return std::binary_search(gone[id].begin(), gone[id].end(), i); }),
              m.end());
    }
    for (WorkNode& n : w.nodes())
      if (n.alive) w.refit(n);
  }
}

}  // namespace

RefinedHierarchy refineHierarchy(const Trajectories& t, const MotionTree& tree, const std::vector<int32_t>& nodeOf,
                                 const RefineOptions& o) {
  if (tree.size() < 1) throw std::invalid_argument("refinement: the tree has no root");
  Work w(t, tree, nodeOf);
  for (size_t id = 0; id < o.maskPart.size() && id < w.nodes().size(); ++id) w.nodes()[id].maskPart = o.maskPart[id];
  RefinedHierarchy r;
  // The source's noise: what a node typically leaves of its Gaussians' motion (the median node
  // residual), at least the configured floor. A learned deformation is non-rigid inside a part
  // by 0.01-0.08 T; a split or a move must explain more than that.
  std::vector<double> spread;
  for (const WorkNode& n : w.nodes())
    if (n.members.size() >= o.minGaussians) spread.push_back(w.residual(n.members, n.motion));
  RefineOptions options = o;
  if (!spread.empty()) {
    std::nth_element(spread.begin(), spread.begin() + static_cast<long>(spread.size() / 2), spread.end());
    options.floor = std::max(o.floor, spread[spread.size() / 2]);
  }
  r.floor = options.floor;
  // Gaussians first: a few in the wrong node are a rigid group that would otherwise split off.
  reassignGaussians(w, options, &r.operations);
  removeTiny(w, options, &r.operations);
  mergeNodes(w, options, &r.operations);
  removeStill(w, options, &r.operations);
  splitNodes(w, options, t, &r.operations);

  // Breadth-first ids from the root; each child's edge by init's rule on its joint.
  std::vector<int> order{0}, idOf(w.nodes().size(), -1);
  idOf[0] = 0;
  for (size_t k = 0; k < order.size(); ++k)
    for (size_t c = 0; c < w.nodes().size(); ++c)
      if (w.nodes()[c].alive && w.nodes()[c].parent == order[k]) {
        idOf[c] = static_cast<int>(order.size());
        order.push_back(static_cast<int>(c));
      }
  std::vector<MotionNode> nodes;
  for (size_t id = 0; id < order.size(); ++id) {
    const WorkNode& n = w.node(order[id]);
    MotionNode m;
    m.id = static_cast<int>(id);
    m.gaussians = n.members.size();
    m.anchor = n.centroid;
    m.canonicalCenter = n.centroid;
    m.color = nodeColor(m.id);
    m.name = id == 0 ? "root" : "node" + std::to_string(id);
    if (id > 0) {
      m.parent = idOf[static_cast<size_t>(n.parent)];
      m.layer = nodes[static_cast<size_t>(m.parent)].layer + 1;
      const auto [pivot, rms] = fitJoint(w.node(n.parent).motion, n.motion, n.centroid);
      const double cost = rms / t.translationRange, residual = w.residual(n.members, n.motion);
      m.edge = edgeFor(cost, residual, o.edges);
      if (m.edge != EdgeType::Unconstrained) m.canonicalCenter = pivot;
      if (m.edge != n.edge) {
        char detail[160];
        std::snprintf(detail, sizeof detail, "%s -> %s: joint cost %.4f T (uc above %.3f, nc above %.3f), rigidity residual %.4f T (nc above %.3f)",
                      edgeTypeName(n.edge), edgeTypeName(m.edge), cost, o.edges.tree.freeCost, o.edges.driftCost, residual,
                      o.edges.nonRigidResidual);
        r.operations.push_back({"edge", order[id], n.parent, 0, cost, o.edges.tree.freeCost, detail});
      }
    }
    if (!n.touched && m.edge == n.edge) m.canonicalCenter = tree.node(order[id]).canonicalCenter;
    // Served networks are trained at their anchors only, so a network keeps its anchor: a node
    // that survives keeps its own, a uc node split off takes the one of the network it copies;
    // a constrained one split off starts at rest (its prediction the same everywhere).
    const bool restStart = n.splitOff && !isIndependent(m.edge);
    if (!restStart) m.anchor = tree.node(n.networkFrom).anchor;
    nodes.push_back(m);
    r.networkFrom.push_back(n.networkFrom);
    // A constrained child split off moved with the node it came from: no local motion of its own.
    r.atRest.push_back(restStart);
  }
  r.tree = MotionTree(std::move(nodes));
  r.nodeOf.assign(t.size(), 0);
  for (size_t c = 0; c < w.nodes().size(); ++c)
    if (w.nodes()[c].alive && idOf[c] >= 0)
      for (size_t i : w.nodes()[c].members) r.nodeOf[i] = idOf[c];
  return r;
}

}  // namespace mhg::train
