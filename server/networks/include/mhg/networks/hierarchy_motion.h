#pragma once
// Includes LibTorch: for the trainer and tests only.
// The hierarchy's motion (paper Eq. 1-3) in LibTorch, differentiable through every node
// network: the global rigid motion of each Gaussian as the tree composes its nodes' local
// motions, in one of two modes.
//   per-Gaussian: each network in a Gaussian's chain is evaluated at that Gaussian's own point
//     (canonical x for root and uc nodes, x moved by the chain above for rc and nc), as the
//     decomposition stage trains them;
//   per-node: each network at its node's anchor (moved by the as-learned parent chain), what
//     the server serves; equal to MotionEngine::learnedGlobal.
#include <torch/torch.h>

#include "mhg/hierarchy/motion_tree.h"
#include "mhg/hierarchy/node_network.h"
#include "mhg/networks/network_stack.h"

namespace mhg::networks {

// Rigid transforms x -> R x + t, one per row: q [B, 4] (w x y z, unit), t [B, 3].
struct RigidBatch {
  torch::Tensor q, t;
  torch::Tensor apply(const torch::Tensor& x) const;  // x [B, 3]
};

enum class MotionMode { PerGaussian, PerNode };

// Global motion of every Gaussian at node time tau. `nodeOf` [N] int64: each Gaussian's node;
// `canonical` [N, 3]: canonical centres (used by the per-Gaussian mode).
RigidBatch hierarchyMotion(NetworkStack& stack, const InputNormalization& norm, const MotionTree& tree,
                           const torch::Tensor& nodeOf, const torch::Tensor& canonical, double tau, MotionMode mode);

// Each network's own output at points of its node, the input moved by the per-node parent
// chain (as the server moves a node's frame): what the decomposition's regularisers read.
// `nodeOf` [B] int64 and `points` [B, 3] canonical; rows come back in the same order.
struct LocalBatch {
  torch::Tensor rotation;     // [B, 3] the rotation vector of R^loc
  torch::Tensor center;       // [B, 3] P (root, uc) or P^C (rc, nc), as predicted
  torch::Tensor translation;  // [B, 3] T^loc
};
LocalBatch localMotion(NetworkStack& stack, const InputNormalization& norm, const MotionTree& tree,
                       const torch::Tensor& nodeOf, const torch::Tensor& points, double tau);

// The networks' input encoding and output decoding, as encodeInput / decodeOutput do them.
torch::Tensor encodeInputs(const NetworkConfig& config, const InputNormalization& norm, const torch::Tensor& x,
                           double tau);
struct PredictionBatch {
  torch::Tensor R;       // [B, 4] unit quaternions, Exp of the predicted rotation vector
  torch::Tensor center;  // [B, 3] P (root, uc) or P_C (rc, nc)
  torch::Tensor T;       // [B, 3]
  torch::Tensor dP;      // [B, 3]
};
PredictionBatch decodeOutputs(const InputNormalization& norm, const torch::Tensor& out);

// Quaternion algebra on rows (w x y z).
torch::Tensor quatMultiply(const torch::Tensor& a, const torch::Tensor& b);
torch::Tensor quatRotate(const torch::Tensor& q, const torch::Tensor& v);
torch::Tensor quatExp(const torch::Tensor& w);  // rotation vectors [B, 3] -> [B, 4]

}  // namespace mhg::networks
