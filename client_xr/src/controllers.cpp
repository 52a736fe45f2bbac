#include "controllers.h"

#include <spdlog/spdlog.h>

#include <cstring>

namespace mhg::xr {
namespace {

constexpr int kL = 1, kR = 2, kB = 3;

XrPath toPath(XrInstance instance, const std::string& text) {
  XrPath p = XR_NULL_PATH;
  check(xrStringToPath(instance, text.c_str(), &p), ("xrStringToPath " + text).c_str());
  return p;
}

HandPose locate(XrSpace space, XrSpace base, XrTime time) {
  XrSpaceLocation loc{XR_TYPE_SPACE_LOCATION};
  HandPose pose;
  if (XR_FAILED(xrLocateSpace(space, base, time, &loc))) return pose;
  const XrSpaceLocationFlags need = XR_SPACE_LOCATION_POSITION_VALID_BIT | XR_SPACE_LOCATION_ORIENTATION_VALID_BIT;
  if ((loc.locationFlags & need) != need) return pose;
  const XrPosef& p = loc.pose;
  pose.orientation = Quat(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z).normalized();
  pose.position = Vec3(p.position.x, p.position.y, p.position.z);
  pose.valid = true;
  return pose;
}

}  // namespace

const std::vector<ProfileBindings>& suggestedBindings() {
  static const std::vector<ProfileBindings> all = {
      {"/interaction_profiles/khr/simple_controller",
       {{"select", "input/select/click"}, {"layer_down", "input/menu/click", kL}, {"freeze", "input/menu/click", kR}}},
      {"/interaction_profiles/oculus/touch_controller",
       {{"select", "input/trigger/value"},
        {"grab", "input/squeeze/value"},
        {"layer_up", "input/y/click", kL},
        {"layer_down", "input/x/click", kL},
        {"layer_up", "input/b/click", kR},
        {"layer_down", "input/a/click", kR},
        {"freeze", "input/thumbstick/click"},
        {"stick", "input/thumbstick"}}},
      {"/interaction_profiles/htc/vive_controller",
       {{"select", "input/trigger/value"},
        {"grab", "input/squeeze/click"},
        {"layer_down", "input/menu/click"},
        {"freeze", "input/trackpad/click"},
        {"stick", "input/trackpad"}}},
      {"/interaction_profiles/valve/index_controller",
       {{"select", "input/trigger/value"},
        {"grab", "input/squeeze/value"},
        {"layer_up", "input/b/click"},
        {"layer_down", "input/a/click"},
        {"freeze", "input/thumbstick/click"},
        {"stick", "input/thumbstick"}}},
      {"/interaction_profiles/microsoft/motion_controller",
       {{"select", "input/trigger/value"},
        {"grab", "input/squeeze/click"},
        {"layer_up", "input/trackpad/click"},
        {"layer_down", "input/menu/click"},
        {"freeze", "input/thumbstick/click"},
        {"stick", "input/thumbstick"}}},
  };
  return all;
}

Controllers::Controllers(XrInstance instance) : instance_(instance) {
  handPaths_[kLeft] = toPath(instance, "/user/hand/left");
  handPaths_[kRight] = toPath(instance, "/user/hand/right");
  XrActionSetCreateInfo setInfo{XR_TYPE_ACTION_SET_CREATE_INFO};
  std::strcpy(setInfo.actionSetName, "mhg");
  std::strcpy(setInfo.localizedActionSetName, "Motion editing");
  check(xrCreateActionSet(instance, &setInfo, &set_), "xrCreateActionSet");
  auto action = [&](const char* name, const char* label, XrActionType type) {
    XrActionCreateInfo ai{XR_TYPE_ACTION_CREATE_INFO};
    ai.actionType = type;
    std::strcpy(ai.actionName, name);
    std::strcpy(ai.localizedActionName, label);
    ai.countSubactionPaths = kHands;
    ai.subactionPaths = handPaths_;
    XrAction a = XR_NULL_HANDLE;
    check(xrCreateAction(set_, &ai, &a), "xrCreateAction");
    return a;
  };
  select_ = action("select", "Select the part pointed at", XR_ACTION_TYPE_FLOAT_INPUT);
  grab_ = action("grab", "Drag the selected part (both hands: move the scene)", XR_ACTION_TYPE_FLOAT_INPUT);
  layerUp_ = action("layer_up", "Coarser layer", XR_ACTION_TYPE_BOOLEAN_INPUT);
  layerDown_ = action("layer_down", "Finer layer", XR_ACTION_TYPE_BOOLEAN_INPUT);
  freeze_ = action("freeze", "Freeze or unfreeze", XR_ACTION_TYPE_BOOLEAN_INPUT);
  stick_ = action("stick", "Speed (x) and motion scale (y)", XR_ACTION_TYPE_VECTOR2F_INPUT);
  aim_ = action("aim", "Aim", XR_ACTION_TYPE_POSE_INPUT);
  grip_ = action("grip", "Grip", XR_ACTION_TYPE_POSE_INPUT);
  const std::pair<const char*, XrAction> byName[] = {{"select", select_},       {"grab", grab_},
                                                     {"layer_up", layerUp_},    {"layer_down", layerDown_},
                                                     {"freeze", freeze_},       {"stick", stick_}};
  for (const ProfileBindings& p : suggestedBindings()) {
    std::vector<XrActionSuggestedBinding> b;
    auto add = [&](XrAction a, const std::string& path, int hands) {
      if (hands & kL) b.push_back({a, toPath(instance, "/user/hand/left/" + path)});
      if (hands & kR) b.push_back({a, toPath(instance, "/user/hand/right/" + path)});
    };
    for (const SuggestedBinding& s : p.bindings)
      for (const auto& [name, a] : byName)
        if (s.action == name) add(a, s.path, s.hands);
    add(aim_, "input/aim/pose", kB);
    add(grip_, "input/grip/pose", kB);
    XrInteractionProfileSuggestedBinding sb{XR_TYPE_INTERACTION_PROFILE_SUGGESTED_BINDING};
    sb.interactionProfile = toPath(instance, p.profile);
    sb.countSuggestedBindings = static_cast<uint32_t>(b.size());
    sb.suggestedBindings = b.data();
    // A runtime may not know every profile; the others still work.
    const XrResult r = xrSuggestInteractionProfileBindings(instance, &sb);
    if (XR_FAILED(r)) spdlog::warn("the runtime refused bindings for {}: {}", p.profile, resultName(r));
  }
}

Controllers::~Controllers() {
  detach();
  if (set_) xrDestroyActionSet(set_);
}

void Controllers::detach() {
  for (int h = 0; h < kHands; ++h) {
    if (aimSpaces_[h]) xrDestroySpace(aimSpaces_[h]);
    if (gripSpaces_[h]) xrDestroySpace(gripSpaces_[h]);
    aimSpaces_[h] = gripSpaces_[h] = XR_NULL_HANDLE;
    selectHeld_[h] = grabHeld_[h] = false;
  }
}

void Controllers::attach(XrSession session) {
  detach();
  XrSessionActionSetsAttachInfo attach{XR_TYPE_SESSION_ACTION_SETS_ATTACH_INFO};
  attach.countActionSets = 1;
  attach.actionSets = &set_;
  check(xrAttachSessionActionSets(session, &attach), "xrAttachSessionActionSets");
  for (int h = 0; h < kHands; ++h) {
    XrActionSpaceCreateInfo si{XR_TYPE_ACTION_SPACE_CREATE_INFO};
    si.subactionPath = handPaths_[h];
    si.poseInActionSpace.orientation.w = 1;
    si.action = aim_;
    check(xrCreateActionSpace(session, &si, &aimSpaces_[h]), "xrCreateActionSpace (aim)");
    si.action = grip_;
    check(xrCreateActionSpace(session, &si, &gripSpaces_[h]), "xrCreateActionSpace (grip)");
  }
}

void Controllers::sync(XrSession session, XrSpace space, XrTime time, bool focused, HandInput (&hands)[kHands]) {
  for (HandInput& h : hands) h = HandInput();
  if (!focused) {
    for (int h = 0; h < kHands; ++h) selectHeld_[h] = grabHeld_[h] = false;
    return;
  }
  XrActiveActionSet active{set_, XR_NULL_PATH};
  XrActionsSyncInfo sync{XR_TYPE_ACTIONS_SYNC_INFO};
  sync.countActiveActionSets = 1;
  sync.activeActionSets = &active;
  if (check(xrSyncActions(session, &sync), "xrSyncActions") == XR_SESSION_NOT_FOCUSED) return;
  for (int h = 0; h < kHands; ++h) {
    XrActionStateGetInfo gi{XR_TYPE_ACTION_STATE_GET_INFO};
    gi.subactionPath = handPaths_[h];
    auto level = [&](XrAction a, bool& held) {
      XrActionStateFloat s{XR_TYPE_ACTION_STATE_FLOAT};
      gi.action = a;
      check(xrGetActionStateFloat(session, &gi, &s), "xrGetActionStateFloat");
      const float v = s.isActive ? s.currentState : 0.0f;
      held = held ? v > 0.45f : v > 0.55f;
      return held;
    };
    auto pressed = [&](XrAction a) {
      XrActionStateBoolean s{XR_TYPE_ACTION_STATE_BOOLEAN};
      gi.action = a;
      check(xrGetActionStateBoolean(session, &gi, &s), "xrGetActionStateBoolean");
      return s.isActive && s.changedSinceLastSync && s.currentState;
    };
    HandInput& in = hands[h];
    in.select = level(select_, selectHeld_[h]);
    in.grab = level(grab_, grabHeld_[h]);
    in.layerUp = pressed(layerUp_);
    in.layerDown = pressed(layerDown_);
    in.freeze = pressed(freeze_);
    XrActionStateVector2f v{XR_TYPE_ACTION_STATE_VECTOR2F};
    gi.action = stick_;
    check(xrGetActionStateVector2f(session, &gi, &v), "xrGetActionStateVector2f");
    if (v.isActive) in.stick = Eigen::Vector2d(v.currentState.x, v.currentState.y);
    in.aim = locate(aimSpaces_[h], space, time);
    in.grip = locate(gripSpaces_[h], space, time);
  }
}

std::string Controllers::currentProfile(XrSession session, int hand) const {
  XrInteractionProfileState s{XR_TYPE_INTERACTION_PROFILE_STATE};
  if (XR_FAILED(xrGetCurrentInteractionProfile(session, handPaths_[hand], &s)) || s.interactionProfile == XR_NULL_PATH)
    return {};
  char text[XR_MAX_PATH_LENGTH];
  uint32_t n = 0;
  if (XR_FAILED(xrPathToString(instance_, s.interactionProfile, sizeof text, &n, text))) return {};
  return text;
}

}  // namespace mhg::xr
