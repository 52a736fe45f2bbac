#pragma once
// Where the hierarchy stages take per-Gaussian motion from: the canonical Gaussians and each
// one's position and rotation at any scene time in [0, 1]. A trained deform stage
// (OUT/deform), the synthetic ground truth (mhg-synth's DATA/gt) and an imported DGS
// checkpoint all answer the same questions, so initialisation and decomposition never ask
// which one they read. No LibTorch in this header.
#include <memory>
#include <string>
#include <vector>

#include "mhg/math/types.h"
#include "mhg/scene/gaussian_cloud.h"

namespace mhg::train {

struct DeformedState {
  std::vector<Vec3f> positions;
  std::vector<Quatf> rotations;  // unit, the Gaussian's own orientation at t
};

class DeformationSource {
 public:
  virtual ~DeformationSource() = default;
  // The Gaussians in canonical space, as the bundle will hold them.
  virtual const GaussianCloud& canonical() const = 0;
  // Every Gaussian at scene time t, in canonical()'s order.
  virtual DeformedState at(double t) const = 0;
  // For logs and provenance: where the motion came from.
  virtual std::string description() const = 0;
  // The low-pass (px^2) the Gaussians were fitted (or drawn) with: what renders of them use.
  virtual float lowPass() const = 0;
};

// T of paper Sec. 4.1 (largestDisplacement) over `times` times sampled uniformly in [0, 1].
double translationRange(const DeformationSource& source, int times);

// OUT/deform of a deform stage. Throws FormatError naming the problem.
std::unique_ptr<DeformationSource> openLearnedSource(const std::string& out);
// DATA/gt of a mhg-synth dataset: the trajectories between their sampled times are
// interpolated (positions linearly, rotations along the shorter arc). Throws FormatError
// naming the file and what is wrong with it (missing, truncated, another Gaussian count).
std::unique_ptr<DeformationSource> openGroundTruthSource(const std::string& data);

}  // namespace mhg::train
