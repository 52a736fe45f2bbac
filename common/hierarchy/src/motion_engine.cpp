#include "mhg/hierarchy/motion_engine.h"

#include "mhg/math/so3.h"

namespace mhg {

MotionEngine::MotionEngine(std::shared_ptr<const MotionTree> tree, std::shared_ptr<const LocalMotionModel> model)
    : tree_(std::move(tree)), model_(std::move(model)) {}

void MotionEngine::Memo::reset(int n) {
  perNode.resize(n);
  for (auto& v : perNode) v.clear();
}

const MotionEngine::Learned& MotionEngine::learned(int id, double tau, Memo& memo) const {
  for (const Learned& l : memo.perNode[id])
    if (l.tau == tau) return l;
  const MotionNode& node = tree_->node(id);
  Learned l;
  l.tau = tau;
  if (isIndependent(node.edge)) {
    l.prediction = model_->predict(id, node.anchor, tau);
    l.global = LocalMotion{l.prediction.R, l.prediction.center, l.prediction.T}.toRigid();
  } else {
    // Copy: the recursive call may grow the parent's memo vector.
    const Rigid parent = learned(node.parent, tau, memo).global;
    l.prediction = model_->predict(id, parent.apply(node.anchor), tau);
    Vec3 P = parent.apply(l.prediction.center);
    if (node.edge == EdgeType::NonRigid) P += l.prediction.perturbation;
    l.global = LocalMotion{l.prediction.R, P, l.prediction.T}.toRigid().compose(parent);
  }
  memo.perNode[id].push_back(l);
  return memo.perNode[id].back();
}

MotionPrediction MotionEngine::learnedPrediction(int node, double tau) const {
  Memo memo;
  memo.reset(tree_->size());
  return learned(node, tau, memo).prediction;
}

Rigid MotionEngine::learnedGlobal(int node, double tau) const {
  Memo memo;
  memo.reset(tree_->size());
  return learned(node, tau, memo).global;
}

void MotionEngine::evaluate(double t, const ControlState& state, MotionFrame* out) const {
  thread_local Memo memo;
  const int n = tree_->size();
  memo.reset(n);
  out->time = t;
  out->version = state.version;
  out->nodes.resize(n);
  // The networks first, in node order: the model's weights lie in that order, and reading
  // them front to back is most of the step's speed (in breadth-first order a 1024-node step
  // takes 1.3x as long). Each node's chain of parents is evaluated on demand, once per time.
  thread_local std::vector<double> taus;
  taus.resize(n);
  for (int id = 0; id < n; ++id) {
    const NodeControls& c = state.nodes[id];
    taus[id] = nodeTime(c.warp, t, state.playback.loop);
    if (c.freeze != FreezeMode::Hold) learned(id, taus[id], memo);
  }
  for (int id : tree_->topologicalOrder()) {
    const MotionNode& node = tree_->node(id);
    const NodeControls& c = state.nodes[id];
    // Network inputs come from the as-learned chain, so edits elsewhere never change them.
    const MotionPrediction pred = c.freeze == FreezeMode::Hold ? c.held : learned(id, taus[id], memo).prediction;
    LocalMotion local{pred.R, pred.center, pred.T};
    if (c.freeze == FreezeMode::Rest) {
      local.R = Quat::Identity();
      local.T = Vec3::Zero();
    }
    const bool independent = isIndependent(node.edge);
    const Rigid& parent = independent ? Rigid() : out->nodes[node.parent].global;
    // The joint sits on the edited parent, so it moves with it.
    if (!independent) {
      local.P = parent.apply(pred.center);
      if (node.edge == EdgeType::NonRigid) local.P += pred.perturbation;
    }
    if (c.scaleRot != 1.0) local.R = so3::power(local.R, c.scaleRot);
    local.T *= c.scaleTrans;
    if (!c.offsetRot.isZero(0)) local.R = so3::exp(c.offsetRot) * local.R;
    local.P += c.offsetPivot;
    local.T += c.offsetTrans;
    NodeFrame& f = out->nodes[id];
    f.local = local;
    f.global = independent ? local.toRigid() : local.toRigid().compose(parent);
  }
}

}  // namespace mhg
