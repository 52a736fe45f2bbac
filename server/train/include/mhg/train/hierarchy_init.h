#pragma once
// The initial motion hierarchy (paper Sec. 3.2) from a deformation source without masks:
// rigid parts (rigid_parts.h) become nodes, the kinematic tree over them (part_tree.h) their
// parents, and each edge's type comes from how the child moves against its parent:
//   uc  the joint residual (no point moves alike under both parts, in units of T) is above
//       `free_cost`: the child moves on its own;
//   nc  otherwise, when the child's own motion is not rigid (its Gaussians' RMS distance from
//       their Kabsch fit, in units of T, is above `nonrigid_residual`) or its joint drifts
//       (residual above `drift_cost`): a perturbation dP of the centre takes up what a fixed
//       joint cannot;
//   rc  a fixed joint on the parent.
// These replace Eq. 4-5, which divide by a variance that vanishes for a part turning about its
// centre and compare an angle's variance (at most pi^2/4) to 0.25 pi^2 (docs/ARCHITECTURE.md).
// No LibTorch in this header.
#include <memory>
#include <string>
#include <vector>

#include "mhg/bundle/model_bundle.h"
#include "mhg/hierarchy/motion_model.h"
#include "mhg/train/part_tree.h"
#include "mhg/train/rigid_parts.h"

namespace mhg::train {

struct HierarchyInitOptions {
  RigidPartOptions parts;
  PartTreeOptions tree;
  // In T units. On the built-in scenes' ground truth rigid parts score at most 0.0003 and
  // 0.0007, their bending fingers 0.006 and 0.0045 (docs/BENCHMARKS.md).
  double nonRigidResidual = 0.002;
  double driftCost = 0.002;
  // A part that turns against its parent by less than this (RMS, radians: the paper's removal
  // at 2% of the rotation range 2 pi) with its joint within `stillJoint` (T units) joins it.
  double stillRotation = 0.02 * 6.283185307179586;
  double stillJoint = 0.02;
};

// The edge a child takes (the rule above): `jointCost` and `residual` in units of T.
EdgeType edgeFor(double jointCost, double residual, const HierarchyInitOptions& options);

struct InitialHierarchy {
  MotionTree tree;               // node 0 the root, parents before children
  std::vector<int32_t> nodeOf;   // per Gaussian
  PartMotions motions;           // indexed by node id
  PartTree partTree;             // indexed by part
  std::vector<int> nodeOfPart;   // part -> node
  double explained = 0;          // share of the feature variance the clustering saw
  std::vector<std::string> merges;  // each part that joined its parent (removeStillParts), why
  MotionRanges ranges;           // 2 pi, S (the canonical Gaussians' bounding diagonal), T
};

InitialHierarchy initHierarchy(const DeformationSource& source, const HierarchyInitOptions& options);
// From parts found otherwise (masks: mask_parts.h); `parts.translationRange` is T.
InitialHierarchy initHierarchy(const DeformationSource& source, const HierarchyInitOptions& options, RigidParts parts);

// The paper's removal (Sec. 3.4) on parts: a part whose rotation against the part it hangs from
// stays below `angleLimit` (radians, RMS over the sampled times) with their joint within
// `jointLimit` (T units) is not a part of its own and joins it, the stillest first; its
// children then hang from the joined group. HDBSCAN cuts a bending part into segments that
// this joins again (robot_arm's fingers at 20K Gaussians). Returns the new labels (0 ..
// parts-1 for every Gaussian), sets `parts`, and adds a line per join to `log`.
std::vector<int> joinStillParts(const PartMotions& motions, const PartTree& tree, double angleLimit,
                                double jointLimit, int* parts, std::vector<std::string>* log);

// The local motion each node of `h` performs (paper Sec. 3.1) when every node's global motion
// is its part's rigid motion: root and uc nodes turn about their centroid, rc and nc nodes
// about their joint P_C, which moves with the parent (dP = 0). What the node networks are
// distilled from before decomposition.
std::shared_ptr<const LocalMotionModel> partLocalMotion(const InitialHierarchy& h);

// Which subtree holds what moves (the Lego test: the shovel's node). A Gaussian moves
// when its largest displacement from its canonical position over `times` evenly spaced times
// exceeds `share` x `size` (S); the node reported is the non-root one whose subtree holds the
// most of the moving Gaussians less the share of the still ones it holds.
struct MovingSubtree {
  double threshold = 0;  // share x S
  size_t moving = 0, still = 0;
  int node = -1;  // -1 when nothing moves or the tree is the root alone
  double movingShare = 0, stillShare = 0;
};
MovingSubtree movingSubtree(const DeformationSource& source, const MotionTree& tree, const std::vector<int32_t>& nodeOf,
                            double size, int times, double share = 0.05);

}  // namespace mhg::train
