#pragma once
// The VR client's actions: one action set with select, grab, layer up and down, freeze, a
// stick and the aim and grip poses on both hands, with suggested bindings for every common
// controller profile (khr/simple, oculus/touch, htc/vive, valve/index, microsoft/motion).
// Each frame's sync turns them into HandInput, poses located in the given space.
#include <string>
#include <vector>

#include "hand_input.h"
#include "openxr.h"

namespace mhg::xr {

// A binding the client suggests: action name and the path below /user/hand/{left,right}.
struct SuggestedBinding {
  std::string action;  // "select", "grab", "layer_up", "layer_down", "freeze", "stick", "aim", "grip"
  std::string path;    // e.g. "input/trigger/value"
  int hands = 3;       // 1 left, 2 right, 3 both
};
struct ProfileBindings {
  std::string profile;  // "/interaction_profiles/oculus/touch_controller"
  std::vector<SuggestedBinding> bindings;
};
// The bindings mhg-xr suggests, one entry per profile.
const std::vector<ProfileBindings>& suggestedBindings();

class Controllers {
 public:
  // Makes the actions and suggests the bindings, once per instance (OpenXR allows no new
  // suggestions once a session has attached them).
  explicit Controllers(XrInstance instance);
  ~Controllers();
  Controllers(const Controllers&) = delete;
  Controllers& operator=(const Controllers&) = delete;

  // Per session: attach() after it is made, detach() (its action spaces) before it goes.
  void attach(XrSession session);
  void detach();
  // Syncs the actions (when the session is focused) and reads both hands at `time`, poses
  // in `space`. Unfocused, every input reads as released and untracked.
  void sync(XrSession session, XrSpace space, XrTime time, bool focused, HandInput (&hands)[kHands]);
  // The profile the runtime chose for a hand (after attach and an interaction-profile
  // event), e.g. "/interaction_profiles/oculus/touch_controller"; empty when none.
  std::string currentProfile(XrSession session, int hand) const;

 private:
  XrInstance instance_;
  XrPath handPaths_[kHands] = {XR_NULL_PATH, XR_NULL_PATH};
  XrActionSet set_ = XR_NULL_HANDLE;
  XrAction select_ = XR_NULL_HANDLE, grab_ = XR_NULL_HANDLE, layerUp_ = XR_NULL_HANDLE, layerDown_ = XR_NULL_HANDLE,
           freeze_ = XR_NULL_HANDLE, stick_ = XR_NULL_HANDLE, aim_ = XR_NULL_HANDLE, grip_ = XR_NULL_HANDLE;
  XrSpace aimSpaces_[kHands] = {XR_NULL_HANDLE, XR_NULL_HANDLE}, gripSpaces_[kHands] = {XR_NULL_HANDLE, XR_NULL_HANDLE};
  // Trigger and squeeze as levels with hysteresis: held above 0.55, released below 0.45.
  bool selectHeld_[kHands] = {false, false}, grabHeld_[kHands] = {false, false};
};

// Controllers attached to one session for the guard's life.
class ControllersAttached {
 public:
  ControllersAttached(Controllers& c, XrSession session) : c_(c) { c_.attach(session); }
  ~ControllersAttached() { c_.detach(); }
  ControllersAttached(const ControllersAttached&) = delete;
  ControllersAttached& operator=(const ControllersAttached&) = delete;

 private:
  Controllers& c_;
};

}  // namespace mhg::xr
