#include "mhg/net/remote_scene.h"

namespace mhg::net {

std::vector<Vec3f> RemoteScene::nodeColors() const {
  return tree.colors();
}

}  // namespace mhg::net
