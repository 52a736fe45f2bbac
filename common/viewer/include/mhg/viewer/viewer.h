#pragma once
// What every client that draws does (the desktop and VR clients): keeps the splat renderer in
// step with the client session. It uploads each new scene, applies the newest streamed
// frame's node transforms, and highlights this client's selection.
#include <memory>
#include <optional>

#include "mhg/net/session.h"
#include "mhg/render/splat_renderer.h"

namespace mhg::viewer {

// Nodes whose Gaussians belong to `node`'s subtree (Gaussians sit on their deepest node).
std::vector<bool> subtreeMask(const MotionTree& tree, int node);
// What pointing at `node` selects on `layer`: its ancestor there, as in the paper's
// layer-wise editing; a node above that layer is selected itself, and -1 stays -1.
int nodeOnLayer(const MotionTree& tree, int node, int layer);

class Viewer {
 public:
  Viewer(render::SplatRenderer& renderer, net::ClientSession& session);

  // Call between frames. True when what the renderer draws changed. With `frame` (a pulled
  // one), that frame is drawn instead of the newest streamed one.
  bool update(const MotionFrame* frame = nullptr);

  std::shared_ptr<const net::RemoteScene> scene() const { return scene_; }
  bool hasFrame() const { return frameCounter_ > 0; }
  const MotionFrame& frame() const { return frame_; }
  uint64_t frameCounter() const { return frameCounter_; }
  const std::optional<ControlState>& state() const { return state_; }
  // This client's selection in the server's state; node -1 when none.
  Selection selection() const;
  // The node a pointer is on (a VR ray, a hovering mouse), tinted lighter with its subtree;
  // -1 for none.
  void setPointed(int node);
  net::ClientSession& session() const { return session_; }

 private:
  render::SplatRenderer& renderer_;
  net::ClientSession& session_;
  std::shared_ptr<const net::RemoteScene> scene_;
  uint64_t generation_ = 0;
  MotionFrame frame_;
  uint64_t frameCounter_ = 0;
  std::optional<ControlState> state_;
  int highlighted_ = -2;  // node whose subtree is highlighted (-1: none)
  int pointed_ = -1;
};

}  // namespace mhg::viewer
