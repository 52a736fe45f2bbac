#pragma once
// The rigid motion of each part over time: per part and sampled time, the Kabsch fit that best
// carries the part's canonical Gaussians onto their deformed positions. The kinematic tree
// reads joints from these motions and the node networks are distilled from them, so both see
// one fit. No LibTorch in this header.
#include <vector>

#include "mhg/math/rigid.h"
#include "mhg/train/deformation_source.h"

namespace mhg::train {

struct PartMotions {
  std::vector<double> times;               // the sampled scene times, uniform over [0, 1]
  std::vector<std::vector<Rigid>> motion;  // [part][time]: canonical -> deformed at times[time]
  // Per part: the RMS distance of its Gaussians from where its rigid motion carries them,
  // over all times, in units of T. Near 0 for a rigid part; a part that bends scores more.
  std::vector<double> residual;
  // Per part: the RMS distance of its Gaussians from their canonical positions over all times,
  // in units of T: how much it moves.
  std::vector<double> movement;
  // [a][b]: how close parts a and b come in canonical space (the least distance between their
  // Gaussians), in units of the canonical bounding diagonal S: about the Gaussians' spacing
  // for parts that touch.
  std::vector<std::vector<double>> contact;
  // [a][b]: the RMS distance between where a's motion and where b's motion carry b's Gaussians
  // over all times, in units of T: how much b moves against a (0 when it moves with it).
  std::vector<std::vector<double>> relative;
  // Per Gaussian: its part. Gaussians the clustering left as noise (-1) go to the part whose
  // motion carries them best, so every Gaussian has a node.
  std::vector<int> labels;
  std::vector<size_t> sizes;  // Gaussians per part after that assignment
  std::vector<Vec3> centroids;  // per part: its canonical Gaussians' mean, after that assignment
  double translationRange = 1;  // T, the unit of residuals and joint costs

  int parts() const { return static_cast<int>(motion.size()); }
  // The part's motion at any t in [0, 1]: between samples, translation linear and rotation
  // along the shorter arc.
  Rigid at(int part, double t) const;
};

// The rigid motion x -> R x + t that best carries points of centroid `a` onto points of
// centroid `b` with cross-covariance H = sum (x - a)(y - b)^T (Kabsch: the rotation of the SVD,
// a reflection turned into a rotation).
Rigid kabsch(const Mat3& H, const Vec3& a, const Vec3& b);

// `labels`: per Gaussian a part 0 .. parts-1, or -1. Every part needs 3 Gaussians.
// Throws std::invalid_argument otherwise.
PartMotions fitPartMotions(const DeformationSource& source, const std::vector<int>& labels, int parts, int times,
                           double translationRange);

}  // namespace mhg::train
