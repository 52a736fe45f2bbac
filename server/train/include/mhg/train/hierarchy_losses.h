#pragma once
// Includes LibTorch. The decomposition's regularisers (paper Eq. 6-8) on per-Gaussian local
// motion predictions of one time. The paper leaves their scale open; here each is a mean, so
// its weight means the same for any node size, and lengths are in units of `scale` (the
// networks' input normalisation), so it means the same for any scene size:
//   L_S (Eq. 6) per node: the mean over ordered pairs of |P_i^C - P_j^C|^2 / scale^2
//       (= 2 x the centres' variance), weighted by the node's alpha, averaged over nodes;
//   L_T (Eq. 7) per node: (1/n) sum_i |r_i - mean r|^2 + |T_i - mean T|^2 / scale^2 with r
//       the rotation vector, averaged over nodes;
//   L_H (Eq. 8) per edge: exp(-|log(Rp^-1 Rc)|_F) with R = Exp(the node's mean rotation
//       vector) and |log R|_F = sqrt(2) x its angle, averaged over edges.
// Nodes without Gaussians (and edges touching one) take no part.
#include <torch/torch.h>

#include <vector>

#include "mhg/hierarchy/motion_tree.h"

namespace mhg::train {

struct LocalPredictions {
  torch::Tensor nodeOf;       // [N] int64
  torch::Tensor rotation;     // [N, 3] rotation vectors of R^loc
  torch::Tensor center;       // [N, 3] P^C
  torch::Tensor translation;  // [N, 3] T^loc
};

// `alpha`: per node (the paper: 0.05 for rc and nc, 0 for uc and the root).
torch::Tensor spatialConsistency(const LocalPredictions& p, const std::vector<double>& alpha, double scale);
torch::Tensor temporalConsistency(const LocalPredictions& p, int nodes, double scale);
torch::Tensor hierarchicalOrthogonality(const LocalPredictions& p, const MotionTree& tree);

// The paper's alpha for each node of `tree`.
std::vector<double> paperAlpha(const MotionTree& tree, double rigid = 0.05);

}  // namespace mhg::train
