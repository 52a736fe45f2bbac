#pragma once
// Built-in articulated scenes made of textured Gaussians, with analytic hierarchical motion
// and full ground truth (hierarchy, edge types, per-Gaussian part labels and trajectories).
#include <memory>
#include <string>
#include <vector>

#include "mhg/bundle/model_bundle.h"
#include "mhg/hierarchy/motion_tree.h"
#include "mhg/scene/gaussian_cloud.h"
#include "mhg/synth/analytic_motion.h"

namespace mhg::synth {

// Bumped whenever a scene's geometry, colours or motion change for the same options, so
// caches of fitted scenes are not reused across versions.
constexpr int kSceneVersion = 2;

struct SynthOptions {
  unsigned seed = 1;
  size_t gaussians = 20000;  // 1K .. 500K
  int shDegree = 3;
  int nodes = 64;  // for "branching" only
};

struct SynthScene {
  std::string name;
  MotionTree tree;
  GaussianCloud cloud;
  std::shared_ptr<const AnalyticMotion> motion;
  double duration = 4.0;  // seconds for scene time 0..1
  Vec3 boundsMin, boundsMax;
  // Non-rigid bend of nc parts: Gaussian i additionally turns by bendWeight[i] * bend(t)
  // about its node's joint before the node's motion; zero for rigid parts.
  std::vector<float> bendWeight;

  double extent() const { return (boundsMax - boundsMin).norm(); }
  // Where every Gaussian truly is at scene time t (the ground-truth trajectories).
  std::vector<Vec3f> groundTruthPositions(double t) const;
  // The Gaussians as they are at scene time t: positions and rotations moved, bends included.
  GaussianCloud posedCloud(double t) const;
};

// The scene as a model bundle without networks: hierarchy, Gaussians, bounds, duration, the
// input normalisation to the scene bounds, the position range (the scene size) and the
// translation range (the largest displacement over 51 times, as from a deformation field).
ModelBundle toBundle(const SynthScene& scene);

// Names of the built-in scenes: robot_arm, pendulum, branching.
std::vector<std::string> sceneNames();
// Throws std::invalid_argument for an unknown name or options out of range.
SynthScene makeScene(const std::string& name, const SynthOptions& options);

}  // namespace mhg::synth
