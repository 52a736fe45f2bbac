#pragma once
// A built-in scene (64 nodes where the scene takes a count) and its true motion without edits:
// the frames that encoding tests send.
#include <memory>
#include <string>
#include <vector>

#include "mhg/hierarchy/motion_engine.h"
#include "mhg/synth/scenes.h"

namespace mhg::test {

struct SceneMotion {
  SceneMotion(const std::string& name, size_t gaussians)
      : scene(makeScene(name, gaussians)),
        tree(std::make_shared<const MotionTree>(scene.tree)),
        engine(tree, scene.motion) {
    state.nodes.resize(tree->size());
    for (const MotionNode& n : tree->nodes()) anchors.push_back(n.anchor);
  }
  MotionFrame at(double t) const {
    MotionFrame f;
    engine.evaluate(t, state, &f);
    return f;
  }

  synth::SynthScene scene;
  std::shared_ptr<const MotionTree> tree;
  MotionEngine engine;
  ControlState state;
  std::vector<Vec3> anchors;

 private:
  static synth::SynthScene makeScene(const std::string& name, size_t gaussians) {
    synth::SynthOptions o;
    o.gaussians = gaussians;
    o.nodes = 64;
    return synth::makeScene(name, o);
  }
};

}  // namespace mhg::test
