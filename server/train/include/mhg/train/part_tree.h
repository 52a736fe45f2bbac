#pragma once
// A kinematic tree over rigid parts: which part each part hangs from. For parts A and B with
// rigid motions M_A(t), M_B(t) (Kabsch fits of their Gaussians), B's motion relative to A,
// Q(t) = M_A(t)^-1 M_B(t), keeps one point fixed when B turns about a joint on A: the pivot p
// minimising sum_t |Q(t) p - p|^2 is that joint, and the RMS of what is left, in units of T,
// is the cost of hanging B from A. The body is the root: of the parts at least half the
// largest's size, the one that moves least (PartMotions::movement); the parts hang
// from each other along the tree of least summed cost (the cost is symmetric, so that is the
// minimum spanning tree) with how close two parts come (PartMotions::contact) breaking ties,
// and a part whose joint costs more than `freeCost` moves on its own (uc): it hangs from the
// part that carries most of its motion (PartMotions::relative, options.carried), else the root.
// No LibTorch here.
#include <utility>
#include <vector>

#include "mhg/math/types.h"
#include "mhg/train/part_motion.h"

namespace mhg::train {

struct PartTreeOptions {
  double freeCost = 0.05;  // in units of T: above it a part moves on its own (uc)
  // A uc part hangs from another part than the root when that part leaves at most this share
  // of the motion the root leaves (RMS, PartMotions::relative).
  double carried = 0.5;
};

struct PartTree {
  int root = -1;              // the body
  std::vector<int> parent;    // per part: the part it hangs from (-1 for the root)
  std::vector<bool> free;     // per part: no joint fits (uc, under the part it moves least against)
  std::vector<double> cost;   // per part: the joint's residual (T units; 0 for the root)
  std::vector<Vec3> pivot;    // per part: the joint in canonical space
};

// The point moving alike under motions A and B (per sampled time) at every time, and the RMS
// of how far apart the two carry it (in scene units). A hinge leaves the point free along its
// axis (and a part that moves with its parent leaves it free altogether): of all the points
// that fit, the one nearest `near` (B's centroid), so the joint sits where the axis passes B.
std::pair<Vec3, double> fitJoint(const std::vector<Rigid>& A, const std::vector<Rigid>& B, const Vec3& near);

PartTree buildPartTree(const PartMotions& motions, const PartTreeOptions& options = {});

}  // namespace mhg::train
