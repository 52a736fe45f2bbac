#include "mhg/hierarchy/motion_tree.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace mhg {

std::array<float, 3> nodeColor(int index, double hueShift, double sat, double val) {
  const double hue = std::fmod(index * 0.618033988749895 + hueShift, 1.0) * 6.0;
  const int sector = static_cast<int>(hue);
  const double f = hue - sector;
  const double p = val * (1 - sat), q = val * (1 - sat * f), t = val * (1 - sat * (1 - f));
  const double rgb[6][3] = {{val, t, p}, {q, val, p}, {p, val, t}, {p, q, val}, {t, p, val}, {val, p, q}};
  const double* c = rgb[sector % 6];
  return {static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])};
}

std::vector<Vec3f> MotionTree::colors() const {
  std::vector<Vec3f> out;
  out.reserve(nodes_.size());
  for (const MotionNode& n : nodes_) out.emplace_back(n.color[0], n.color[1], n.color[2]);
  return out;
}

const char* edgeTypeName(EdgeType e) {
  switch (e) {
    case EdgeType::Root: return "root";
    case EdgeType::Unconstrained: return "uc";
    case EdgeType::Rigid: return "rc";
    case EdgeType::NonRigid: return "nc";
  }
  return "?";
}

bool parseEdgeType(const std::string& s, EdgeType* e) {
  if (s == "root") *e = EdgeType::Root;
  else if (s == "uc") *e = EdgeType::Unconstrained;
  else if (s == "rc") *e = EdgeType::Rigid;
  else if (s == "nc") *e = EdgeType::NonRigid;
  else return false;
  return true;
}

MotionTree::MotionTree(std::vector<MotionNode> nodes) : nodes_(std::move(nodes)) { index(); }

void MotionTree::index() {
  const int n = size();
  children_.assign(n, {});
  layers_ = 0;
  // Indexed by position, so a node with a wrong id cannot index out of range.
  for (int i = 0; i < n; ++i) {
    const MotionNode& m = nodes_[i];
    if (m.parent >= 0 && m.parent < n && m.parent != i) children_[m.parent].push_back(i);
    layers_ = std::max(layers_, m.layer + 1);
  }
  // Breadth-first from the roots; nodes on a cycle never appear, which validate() reports.
  order_.clear();
  for (int i = 0; i < n; ++i)
    if (nodes_[i].parent < 0) order_.push_back(i);
  for (size_t i = 0; i < order_.size() && order_.size() <= static_cast<size_t>(n); ++i)
    for (int c : children_[order_[i]]) order_.push_back(c);
}

std::string MotionTree::validate() const {
  const int n = size();
  if (n == 0) return "the hierarchy has no nodes";
  int roots = 0;
  std::set<std::string> names;
  for (int i = 0; i < n; ++i) {
    const MotionNode& m = nodes_[i];
    const std::string where = "node " + std::to_string(i);
    if (m.id != i) return where + " has id " + std::to_string(m.id) + " (ids must equal their index)";
    if (m.name.empty()) return where + " has no name";
    if (!names.insert(m.name).second) return where + " repeats the name '" + m.name + "'";
    for (float c : m.color)
      if (!(c >= 0.0f && c <= 1.0f)) return where + " has a colour outside [0,1]";
    if (!m.canonicalCenter.allFinite() || !m.anchor.allFinite()) return where + " has a non-finite centre";
    if (m.parent == -1) {
      ++roots;
      if (m.edge != EdgeType::Root) return where + " has no parent but edge '" + edgeTypeName(m.edge) + "'";
      if (m.layer != 0) return where + " is a root on layer " + std::to_string(m.layer);
      continue;
    }
    if (m.parent < 0 || m.parent >= n) return where + " has parent " + std::to_string(m.parent) + " out of range";
    if (m.parent == i) return where + " is its own parent";
    if (m.edge == EdgeType::Root) return where + " has a parent but edge 'root'";
    const int expected = nodes_[m.parent].layer + 1;
    if (m.layer != expected)
      return where + " is on layer " + std::to_string(m.layer) + " but its parent " + std::to_string(m.parent) +
             " is on layer " + std::to_string(expected - 1) + " (parents sit one layer up)";
  }
  if (roots != 1) return "the hierarchy has " + std::to_string(roots) + " roots (exactly one expected)";
  if (static_cast<int>(order_.size()) != n) return "the hierarchy has a cycle";
  return {};
}

}  // namespace mhg
