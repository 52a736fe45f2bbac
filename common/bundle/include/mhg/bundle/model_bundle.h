#pragma once
// Model bundle format v1 (docs/FORMAT.md): a directory with bundle.json (hierarchy, scene,
// network shape), gaussians.ply (INRIA layout plus node_id) and networks.pt (the node
// networks as a LibTorch archive, read by the server, which links LibTorch).
#include <string>

#include "mhg/hierarchy/motion_tree.h"
#include "mhg/hierarchy/node_network.h"
#include "mhg/scene/gaussian_cloud.h"

namespace mhg {

constexpr int kBundleFormatVersion = 1;
constexpr const char* kBundleJson = "bundle.json";
constexpr const char* kBundleGaussians = "gaussians.ply";
constexpr const char* kBundleNetworks = "networks.pt";

struct MotionRanges {  // paper Sec. 4.1: thresholds are relative to these
  double rotation = 6.283185307179586;
  double position = 1.0;     // S, the object size
  double translation = 1.0;  // T, the largest absolute translation
};

// The translation range T of paper Sec. 4.1 as one sample of the deformation field gives it:
// the largest absolute coordinate of any Gaussian's displacement from its canonical position
// (`moved`: the positions at one time, in `canonical`'s order). T is the largest over times.
double largestDisplacement(const GaussianCloud& canonical, const std::vector<Vec3f>& moved);

struct ModelBundle {
  std::string sceneName;
  double duration = 4.0;  // seconds for scene time 0..1
  Vec3 boundsMin = Vec3::Zero(), boundsMax = Vec3::Ones();
  MotionRanges ranges;
  MotionTree tree;
  GaussianCloud cloud;
  NetworkConfig networkConfig;
  InputNormalization normalization;
  std::string provenance;  // free-form JSON object text (who made it, fit error...)

  double extent() const { return (boundsMax - boundsMin).norm(); }
  // Empty when tree, cloud and metadata agree, else the first problem.
  std::string validate() const;
};

// Reads bundle.json and gaussians.ply (not the networks). Throws FormatError naming the file.
ModelBundle readBundle(const std::string& dir);

// Writes bundle.json and gaussians.ply into `dir` (created if needed). Files are written
// under temporary names and renamed into place, so a failure never destroys a saved bundle.
void writeBundle(const std::string& dir, const ModelBundle& bundle);

}  // namespace mhg
