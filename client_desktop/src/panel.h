#pragma once
// The ImGui control panel: connection, hierarchy by layer, the selected node's controls
// (freeze, offset, scale, time-warp, reset), playback, view options and stats. Every widget
// shows the server's state, so edits made by other clients appear as they happen.
#include <string>

#include "mhg/render/splat_renderer.h"
#include "mhg/viewer/viewer.h"

namespace mhg::desktop {

using viewer::Viewer;

struct UiState {
  int layer = 0;  // the layer clicks in the viewport select at
  bool colorByNode = false;
  bool highlight = true;
  Vec3f background = Vec3f(0.09f, 0.09f, 0.11f);
  bool showPanel = true;
  bool frameScene = false;       // set by the panel: re-frame the camera
  bool screenshot = false;       // set by the panel: save the next frame
};

struct PanelStats {
  double fps = 0;  // frames drawn per second
  render::FrameTimings gpu;
  std::string device;
};

class Panel {
 public:
  void draw(Viewer& viewer, UiState& ui, const PanelStats& stats);
  // Sends a command, keeping its error (shown in the panel) when the server refuses it.
  void send(Viewer& viewer, const Command& command);
  // Selects `node` (or its ancestor on ui.layer) for this client.
  void select(Viewer& viewer, UiState& ui, int node);

 private:
  void drawConnection(Viewer& viewer);
  void drawHierarchy(Viewer& viewer, UiState& ui);
  void drawTreeNode(Viewer& viewer, UiState& ui, int id, int selected);
  void drawNodeControls(Viewer& viewer, int node);
  void drawPlayback(Viewer& viewer);
  void drawView(UiState& ui);
  void drawStats(Viewer& viewer, const PanelStats& stats);

  std::string error_;
  int seenLayer_ = 0, seenNode_ = -1;
};

}  // namespace mhg::desktop
