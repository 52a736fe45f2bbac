#pragma once
// Evaluates the motion hierarchy at a scene time under a control state: per node, the
// network (or freeze) at the node's own time, rotation centre, scale, offset, and the
// composition of Eq. 1-3 into a global transform.
#include <cstdint>
#include <memory>
#include <vector>

#include "mhg/hierarchy/controls.h"
#include "mhg/hierarchy/motion_model.h"
#include "mhg/hierarchy/motion_tree.h"

namespace mhg {

struct NodeFrame {
  Rigid global;       // x(t) = R x + t for the node's Gaussians
  LocalMotion local;  // local motion after controls
};

struct MotionFrame {
  double time = 0.0;
  uint64_t version = 0;
  std::vector<NodeFrame> nodes;
};

class MotionEngine {
 public:
  MotionEngine(std::shared_ptr<const MotionTree> tree, std::shared_ptr<const LocalMotionModel> model);

  const MotionTree& tree() const { return *tree_; }

  // Thread-safe; reuses `out`'s storage.
  void evaluate(double t, const ControlState& state, MotionFrame* out) const;

  // As learned (no controls) at node time tau: the network's prediction and global motion.
  MotionPrediction learnedPrediction(int node, double tau) const;
  Rigid learnedGlobal(int node, double tau) const;

 private:
  struct Learned {
    double tau;
    MotionPrediction prediction;
    Rigid global;
  };
  // Memo of as-learned results per node for the distinct node times of one frame.
  struct Memo {
    std::vector<std::vector<Learned>> perNode;
    void reset(int n);
  };
  const Learned& learned(int node, double tau, Memo& memo) const;

  std::shared_ptr<const MotionTree> tree_;
  std::shared_ptr<const LocalMotionModel> model_;
};

}  // namespace mhg
