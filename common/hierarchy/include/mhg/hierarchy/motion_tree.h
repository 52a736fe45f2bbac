#pragma once
// The motion hierarchy of paper Sec. 3.1: a tree of nodes, each owning a Gaussian group,
// joined to its parent by an edge of type uc, rc or nc.
#include <array>
#include <string>
#include <vector>

#include "mhg/math/types.h"

namespace mhg {

enum class EdgeType {
  Root,           // the tree's root: moves on its own
  Unconstrained,  // uc: child motion not affected by the parent (Eq. 1)
  Rigid,          // rc: child motion composed with the parent's (Eq. 2-3)
  NonRigid,       // nc: as rc plus a rotation-centre perturbation dP
};

const char* edgeTypeName(EdgeType e);  // "root", "uc", "rc", "nc"
bool parseEdgeType(const std::string& s, EdgeType* e);

// True where the node's global motion is its local motion alone (root and uc).
inline bool isIndependent(EdgeType e) { return e == EdgeType::Root || e == EdgeType::Unconstrained; }

// Well-separated colours for nodes 0, 1, 2, ...: hues a golden angle apart (plus `hueShift`),
// at the given saturation and value.
std::array<float, 3> nodeColor(int index, double hueShift = 0.0, double saturation = 0.65, double value = 0.88);

struct MotionNode {
  int id = 0;
  int parent = -1;
  int layer = 0;
  EdgeType edge = EdgeType::Root;
  std::string name;
  std::array<float, 3> color = {1, 1, 1};
  Vec3 canonicalCenter = Vec3::Zero();  // P_C: the rotation centre in canonical space
  Vec3 anchor = Vec3::Zero();           // representative point where serving evaluates the network
  size_t gaussians = 0;                 // Gaussians owned (this node is their deepest)
};

class MotionTree {
 public:
  MotionTree() = default;
  explicit MotionTree(std::vector<MotionNode> nodes);

  const std::vector<MotionNode>& nodes() const { return nodes_; }
  const MotionNode& node(int id) const { return nodes_[id]; }
  MotionNode& node(int id) { return nodes_[id]; }
  int size() const { return static_cast<int>(nodes_.size()); }
  int layerCount() const { return layers_; }
  bool contains(int id) const { return id >= 0 && id < size(); }
  const std::vector<int>& children(int id) const { return children_[id]; }
  // Parents before children.
  const std::vector<int>& topologicalOrder() const { return order_; }
  // Every node's colour, by id.
  std::vector<Vec3f> colors() const;

  // Empty when the tree is well formed: ids equal indices, exactly one root (parent -1,
  // edge root, layer 0), every parent exists and sits one layer up, finite centres,
  // colours in [0,1], non-empty names. Otherwise the first problem found.
  std::string validate() const;

 private:
  void index();

  std::vector<MotionNode> nodes_;
  std::vector<std::vector<int>> children_;
  std::vector<int> order_;
  int layers_ = 0;
};

}  // namespace mhg
