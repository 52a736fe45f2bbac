#pragma once
// A scene as a client receives it from mhg-server: hierarchy, canonical Gaussians, bounds.
#include <string>

#include "mhg/hierarchy/motion_tree.h"
#include "mhg/scene/gaussian_cloud.h"

namespace mhg::net {

struct RemoteScene {
  std::string name;
  MotionTree tree;
  GaussianCloud cloud;
  Vec3 boundsMin = Vec3::Zero(), boundsMax = Vec3::Zero();
  double duration = 1.0;  // seconds for scene time 0..1
  int layers = 0;

  std::vector<Vec3f> nodeColors() const;
};

}  // namespace mhg::net
