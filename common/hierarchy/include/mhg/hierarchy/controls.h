#pragma once
// The control state of paper Sec. 3.5 (freeze, offset, scale, time-warp per node; global
// playback; per-client selection). Values are absolute, so a retried command is harmless.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mhg/hierarchy/local_motion.h"

namespace mhg {

enum class FreezeMode {
  None,
  Rest,  // local motion is identity (R = I, T = 0): the node's network is disabled
  Hold,  // local motion held at its value when the freeze was applied
};

const char* freezeModeName(FreezeMode m);  // "none", "rest", "hold"

struct TimeWarp {
  double speed = 1.0;
  double delay = 0.0;
  std::optional<double> hold;  // node time fixed here when set
};

struct NodeControls {
  FreezeMode freeze = FreezeMode::None;
  MotionPrediction held;  // the prediction captured by a Hold freeze
  Vec3 offsetRot = Vec3::Zero();    // axis-angle, radians: R <- Exp(rot) R
  Vec3 offsetPivot = Vec3::Zero();  // P <- P + pivot
  Vec3 offsetTrans = Vec3::Zero();  // T <- T + trans
  double scaleRot = 1.0;            // R <- Exp(s Log R)
  double scaleTrans = 1.0;          // T <- s T
  TimeWarp warp;
  std::string editedBy;  // who made the last edit of this node (not a control: isDefault ignores it)

  bool isDefault() const;
};

struct Playback {
  bool playing = true;
  double speed = 1.0;
  bool loop = true;
  // Scene time is anchorTime at wall-clock anchorWall and advances from there while playing.
  double anchorTime = 0.0;
  double anchorWall = 0.0;
  std::string editedBy;  // who changed the playback last
};

struct Selection {
  std::string client;
  int layer = 0;
  int node = -1;  // -1: a layer but no node
};

struct ControlState {
  uint64_t version = 0;
  std::vector<NodeControls> nodes;
  Playback playback;
  std::vector<Selection> selections;
};

// Scene time in [0, 1]: wrapped when looping, clamped when playing once.
double wrapTime(double t, bool loop);
// Scene time of the playback clock at wall-clock second `wall`, for a scene of `duration` s.
double playbackTime(const Playback& p, double wall, double duration);
// Node time tau of paper Sec. 3.5: speed (t - delay), wrapped or clamped, or the hold time.
double nodeTime(const TimeWarp& w, double t, bool loop);

}  // namespace mhg
