#pragma once
// Reassignment by the masks (ours; the paper's reassignment reads motion alone). Init's mask
// votes (mask_parts.h) pose the Gaussians with the deformation field, which smears a small,
// fast part (the learned robot arm's fingers) over its neighbours; once decomposition has
// trained the hierarchy, its motion poses them as served, rigidly with their nodes, so the
// votes are asked again under it:
// - each Gaussian's mask id of most weight, posed by `posed` (the served motion);
// - a node's part is the mask id most of its own Gaussians' weight votes for;
// - a Gaussian moves to the node whose part it votes for when more than `share` of its weight
//   lies on that part, its own node's part is another (a part that two nodes hold after a
//   split keeps its Gaussians where they are), and its weight is at least `weight` times the
//   median of that node's Gaussians' (a Gaussian hidden inside a part shows only where it
//   shines through the part in front: little weight, on the wrong part; 4.7% of the true
//   robot arm's at 48x48 without this rule); a node never drops below `minGaussians` (its
//   moves out are undone).
// No LibTorch in this header.
#include <cstdint>
#include <vector>

#include "mhg/dataset/dnerf.h"
#include "mhg/train/deformation_source.h"

namespace mhg::train {

struct MaskReassignOptions {
  int level = 1;        // mask level (1 coarse .. split.maskLevels() fine)
  double share = 0.5;   // of a Gaussian's weight on its new node's part
  double weight = 0.25; // of the median weight of the new node's Gaussians on its part
  size_t minGaussians = 3;
  float lowPass = 0.3f;  // px^2, what the Gaussians were fitted with
};

struct MaskMove {
  int from = -1, to = -1;
  size_t gaussians = 0;
  double share = 0;  // mean share of the moved Gaussians' weight on their new node's part
};

struct MaskReassignment {
  std::vector<int32_t> nodeOf;    // per Gaussian, after the moves
  std::vector<int> maskIdOfNode;  // per node: its part's mask id, 0 where none
  std::vector<MaskMove> moves;    // per (from, to) pair with moves
  size_t moved = 0;
};

// `posed.canonical()`: the Gaussians with their node ids (`nodeIds`, nodes 0 .. nodes-1);
// `split`: the training views with masks; `stay`: Gaussians not to move (empty: none; the
// refine stage moves each at most once, so that where the masks and the motion disagree on a
// Gaussian at a joint the rounds still end). Throws std::invalid_argument when the split
// lacks the mask level.
MaskReassignment reassignByMasks(const DeformationSource& posed, int nodes, const dataset::Split& split,
                                 const MaskReassignOptions& options, const std::vector<bool>& stay = {});

}  // namespace mhg::train
