#pragma once
// One round of the paper's refinement (Sec. 3.4): reassign, merge, remove, split, then the
// edges, on a hierarchy over a deformation source. Decided where the paper is self-defeating
// (docs/ARCHITECTURE.md):
// - local motion is read off the source, not off the node networks: decomposition trains each
//   network at its node's anchor (what is served), so the networks say nothing about how one
//   Gaussian moves against its node; the source does. A node's motion is the rigid motion that
//   best carries its Gaussians (a Kabsch fit per sampled time, as init's parts);
// - every scalar is gauge-free (no choice of rotation centre enters): a Gaussian's *residual*
//   under a motion is the RMS over the sampled times of |A(t) x - x(t)| in units of T, a
//   node's the RMS over its Gaussians; the noise level, the larger of `floor` and the median
//   node residual of the input (a learned deformation is non-rigid inside a part by 0.01-0.08
//   T), is added to residuals before they are compared as ratios;
// - reassign first (up to `passes` times; a few Gaussians in the wrong node are a rigid group
//   that would otherwise split off): of a node's Gaussians the `outliers` share worst carried
//   by its motion each moves to the candidate node (uc nodes of its layer for uc, its siblings
//   for rc/nc; its parent and children for both) that carries it best, when its residual is
//   more than (1 + `reassign`) times the candidate's (the "100%") and above it by more than
//   `floor` plus the node's own residual (what a part that bends leaves anyway);
// - merge: two nodes that may merge (siblings on rc/nc edges, or uc nodes of one layer) when
//   one rigid motion carries both at most `merge` (the "10%") worse than their own motions
//   do, the best pair first, smaller into larger;
// - remove: a node its parent's motion carries (residual below `remove` T) and that never
//   turns against it by more than `remove` x 2 pi joins it, the stillest first; its children
//   move up to the parent, which takes the larger one's network;
// - split: the best two-way rigid split of a node (the worst-carried Gaussian's neighbourhood
//   against the rest, then assign-and-refit) fires when the node's residual is more than
//   `split` times the halves' (the "150%"), so a merge would not undo it. A uc node's second
//   half becomes a uc sibling; any other node keeps the half nearer its parent's motion and
//   the other becomes an nc child one layer down (at rest: see atRest); its children hang
//   from the half that carries their joint best. New nodes are tried again;
// - edges: each child's type by init's rule (edgeFor) on its joint against its parent, which
//   replaces EVR and sim (on 6-D (r, T) samples three of six components always explain half).
// No LibTorch in this header.
#include <string>
#include <vector>

#include "mhg/hierarchy/motion_tree.h"
#include "mhg/train/deformation_source.h"
#include "mhg/train/hierarchy_init.h"

namespace mhg::train {

struct RefineOptions {
  double merge = 0.10;     // share: the union carried at most this much worse
  double remove = 0.02;    // T units (carried) and 2 pi units (turn)
  double split = 1.5;      // ratio of residuals
  double reassign = 1.0;   // ratio over 1
  double outliers = 0.10;  // share of a node's Gaussians considered for reassignment
  double floor = 0.01;     // T units: the least noise level (see above)
  int passes = 4;          // reassignment passes per round (the paper's 20k / 5k)
  size_t minGaussians = 3;  // a node with fewer is removed
  // Per node of the tree given: the mask part it shows (0: none). Nodes of two different parts
  // are never merged nor removed into each other: the masks say they are two parts however
  // alike they move (init keeps mask parts apart for the same reason).
  std::vector<int> maskPart;
  HierarchyInitOptions edges;  // the edge rule's thresholds
};

// Every Gaussian's position at sampled times, read from the source once.
struct Trajectories {
  std::vector<double> times;
  std::vector<Vec3> canonical;
  std::vector<std::vector<Vec3f>> at;  // [time][Gaussian]
  double translationRange = 1;         // T

  static Trajectories sample(const DeformationSource& source, int times, double translationRange);
  size_t size() const { return canonical.size(); }
};

struct RefineOperation {
  std::string kind;      // merge, remove, split, reassign, edge (and the stage's mask_reassign)
  int node = -1;         // ids before the round (a split's new node: -1)
  int other = -1;        // merge: the node joined; remove: the parent; reassign: the target
  size_t gaussians = 0;  // moved
  double value = 0;      // the scalar tested
  double threshold = 0;  // what it was tested against
  std::string detail;
};

struct RefinedHierarchy {
  MotionTree tree;               // parents before children, breadth-first ids
  std::vector<int32_t> nodeOf;   // per Gaussian
  std::vector<int> networkFrom;  // per node: the node (before the round) whose network it takes
  // Per node: true for a child split off on an rc/nc edge, whose network starts predicting no
  // local motion, so it moves with its parent as its Gaussians did before the split (a copy of
  // the network it came from would move them by that node's motion twice).
  std::vector<bool> atRest;
  std::vector<RefineOperation> operations;
  double floor = 0;  // the noise level used: max(options.floor, the median node residual)
};

// One round. `tree`, `nodeOf`: the hierarchy before it (every node with Gaussians). The result
// equals the input (and has no operations) when nothing fires. A round that leaves one node
// gives a valid root-only tree.
RefinedHierarchy refineHierarchy(const Trajectories& motion, const MotionTree& tree, const std::vector<int32_t>& nodeOf,
                                 const RefineOptions& options);

}  // namespace mhg::train
