#pragma once
// What the controllers do to the scene (issue: the VR client's controls), apart from OpenXR
// and the renderer so that it can be tested on its own. Per frame it takes both hands, the
// node under each hand's ray and the server's state, and returns the commands to send and
// the viewer's placement of the scene:
// - trigger: select the node under the ray on the current layer (nothing there: deselect);
// - layer buttons: the current layer up (coarser, keeping the selected node's ancestor)
//   or down (finer, wrapping past the last);
// - squeeze and drag: offset the selected node; translation follows the hand in scene
//   coordinates, the wrist's turn rotates the node about its pivot;
// - stick x: the selected node's time-warp speed (without a selection: the playback
//   speed), stick y: its motion scale; both change at a rate set by the deflection;
// - freeze button: freeze (hold) or unfreeze the selected node;
// - both squeezes: move, turn and scale the whole scene for this viewer.
#include <optional>
#include <string>
#include <vector>

#include "hand_input.h"
#include "mhg/control/commands.h"
#include "mhg/net/remote_scene.h"
#include "stage_view.h"

namespace mhg::xr {

struct InteractionSettings {
  double stickDeadzone = 0.2;
  double speedRate = 1.0;  // speed units per second at full deflection
  double scaleRate = 1.0;  // motion-scale units per second at full deflection
  double maxMotionScale = 3.0;
};

// A command and, for the continuous ones (a drag, a stick), a key: a newer command with the
// same key replaces one not yet sent.
struct Edit {
  Command command;
  std::string key;  // empty: every one is sent, in order
};

class Interaction {
 public:
  Interaction(std::string client, InteractionSettings settings = {});

  // One frame. `picked[h]` is the node under hand h's ray (-1: none); `state` the newest
  // control state (null before the first); `dt` the seconds since the last frame.
  std::vector<Edit> update(const HandInput (&hands)[kHands], const int (&picked)[kHands], const net::RemoteScene& scene,
                           const ControlState* state, double dt);

  const StageView& view() const { return view_; }
  void setView(const StageView& view) { view_ = view; }
  // This client's selection as it last set it (or the server's, when that changed since).
  int layer() const { return layer_; }
  int selected() const { return node_; }
  bool dragging() const { return drag_.has_value(); }
  bool grabbing() const { return grab_.has_value(); }

 private:
  struct Drag {
    int hand = 0, node = -1;
    Quat grip0;
    Vec3 hand0, rot0, trans0;
  };
  void syncSelection(const ControlState* state);
  void select(std::vector<Edit>& out, int layer, int node);
  void sticks(std::vector<Edit>& out, const HandInput (&hands)[kHands], const ControlState* state, double dt);

  std::string client_;
  InteractionSettings settings_;
  StageView view_;
  int layer_ = 0, node_ = -1;
  int seenLayer_ = 0, seenNode_ = -1;  // the server's selection for this client, last seen
  bool wasSelecting_[kHands] = {false, false}, wasGrabbing_[kHands] = {false, false};
  std::optional<Drag> drag_;
  std::optional<TwoHandGrab> grab_;
  // A stick gesture's value, integrated here while the server's state catches up.
  std::optional<double> speed_, motionScale_;
};

}  // namespace mhg::xr
