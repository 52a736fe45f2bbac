#include "mhg/viewer/viewer.h"

#include <spdlog/spdlog.h>

namespace mhg::viewer {

std::vector<bool> subtreeMask(const MotionTree& tree, int node) {
  std::vector<bool> mask(tree.size(), false);
  if (!tree.contains(node)) return mask;
  std::vector<int> stack{node};
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    mask[n] = true;
    for (int c : tree.children(n)) stack.push_back(c);
  }
  return mask;
}

int nodeOnLayer(const MotionTree& tree, int node, int layer) {
  if (!tree.contains(node)) return -1;
  while (tree.node(node).layer > layer && tree.node(node).parent >= 0) node = tree.node(node).parent;
  return node;
}

Viewer::Viewer(render::SplatRenderer& renderer, net::ClientSession& session) : renderer_(renderer), session_(session) {}

Selection Viewer::selection() const {
  if (state_)
    for (const Selection& s : state_->selections)
      if (s.client == session_.options().client) return s;
  return {session_.options().client, 0, -1};
}

void Viewer::setPointed(int node) {
  if (!scene_ || node == pointed_) return;
  pointed_ = node;
  renderer_.setPointed(subtreeMask(scene_->tree, node));
}

bool Viewer::update(const MotionFrame* pulled) {
  bool changed = false;
  if (session_.sceneGeneration() != generation_) {
    scene_ = session_.scene();
    generation_ = session_.sceneGeneration();
    renderer_.setScene(scene_->cloud, scene_->nodeColors());
    spdlog::info("scene '{}': {} Gaussians, {} nodes in {} layers", scene_->name, scene_->cloud.size(),
                 scene_->tree.size(), scene_->layers);
    frameCounter_ = 0;
    highlighted_ = -2;
    pointed_ = -1;
    changed = true;
  }
  if (!scene_) return false;
  uint64_t counter = 0;
  MotionFrame next;
  bool fresh = false;
  if (pulled) {
    next = *pulled;
    counter = frameCounter_ + 1;
    fresh = true;
  } else {
    fresh = session_.latestFrame(&next, &counter) && counter != frameCounter_;
  }
  if (fresh && static_cast<int>(next.nodes.size()) == scene_->tree.size()) {
    frame_ = std::move(next);
    frameCounter_ = counter;
    std::vector<Rigid> transforms;
    transforms.reserve(frame_.nodes.size());
    for (const NodeFrame& n : frame_.nodes) transforms.push_back(n.global);
    renderer_.setNodeTransforms(transforms);
    changed = true;
  }
  state_ = session_.state();
  const int selected = selection().node;
  if (selected != highlighted_) {
    renderer_.setHighlight(subtreeMask(scene_->tree, selected));
    highlighted_ = selected;
    changed = true;
  }
  return changed;
}

}  // namespace mhg::viewer
