#pragma once
// The scripted world of the headless runtime: a timeline of head and hand poses, input values
// and session events, read from the JSON file MHG_XR_SCRIPT names (format and example in
// docs/USER_GUIDE.md, "The headless OpenXR runtime"). Times are seconds since
// xrCreateInstance. Poses are interpolated between keys (linear position, slerp orientation)
// and held outside them; an input holds its last value; paths are checked against the
// scripted interaction profile.
#include <stdexcept>
#include <string>
#include <vector>

#include "mhg/math/types.h"

namespace mhg::xr {

struct Pose {
  Quatf orientation = Quatf::Identity();
  Vec3f position = Vec3f::Zero();
};
Pose compose(const Pose& a, const Pose& b);  // b expressed in a, then a in its parent
Pose inverse(const Pose& p);

struct PoseKey {
  double t = 0;
  Pose pose;
};

// A piecewise pose: held before the first key and after the last.
struct PoseTrack {
  std::vector<PoseKey> keys;  // sorted by t, never empty
  Pose at(double t) const;
};

struct InputKey {
  double t = 0;
  std::string path;  // e.g. /user/hand/right/input/trigger/value, /user/hand/left/input/thumbstick
  float x = 0, y = 0;
};

enum class ScriptEvent { ExitRequest, LossPending };
struct EventKey {
  double t = 0;
  ScriptEvent kind = ScriptEvent::ExitRequest;
};

enum class Hand { Left = 0, Right = 1 };

struct Script {
  std::string interactionProfile = "/interaction_profiles/khr/simple_controller";
  PoseTrack head;
  PoseTrack grip[2], aim[2];  // by Hand
  std::vector<InputKey> inputs;  // sorted by t
  std::vector<EventKey> events;  // sorted by t

  // The value of an input path at t (0, 0 before its first key) and when it last changed.
  struct Sample {
    float x = 0, y = 0;
    double changedAt = -1;  // < 0: never set
  };
  Sample input(const std::string& path, double t) const;
};

// The defaults: head at 1.6 m looking down -z, hands 0.2 m either side, 0.4 m ahead.
Script defaultScript();

// A script that cannot be used; what() names the file and the problem (with its JSON path).
struct ScriptError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
Script parseScript(const std::string& text, const std::string& source);
Script loadScript(const std::string& path);

}  // namespace mhg::xr
