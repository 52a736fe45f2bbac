#include "mhg/net/remote_scene.h"

namespace mhg::net {

std::vector<Vec3f> RemoteScene::nodeColors() const {
  std::vector<Vec3f> colors;
  colors.reserve(tree.size());
  for (const MotionNode& n : tree.nodes()) colors.emplace_back(n.color[0], n.color[1], n.color[2]);
  return colors;
}

}  // namespace mhg::net
