// Spaces and views. The world is the STAGE space (the floor's centre, y up); LOCAL is where
// the head starts, turned upright; VIEW follows the head; an action space follows the hand
// pose its action is bound to. Poses come from the script at the time asked.
#include <algorithm>
#include <cmath>

#include "api.h"
#include "two_call.h"
#include "view_config.h"

namespace mhg::xr {
namespace {

Pose toPose(const XrPosef& p) {
  return {Quatf(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z).normalized(),
          Vec3f(p.position.x, p.position.y, p.position.z)};
}

XrPosef toXr(const Pose& p) {
  XrPosef out;
  out.orientation = {p.orientation.x(), p.orientation.y(), p.orientation.z(), p.orientation.w()};
  out.position = {p.position.x(), p.position.y(), p.position.z()};
  return out;
}

bool validPose(const XrPosef& p) {
  const float n = p.orientation.x * p.orientation.x + p.orientation.y * p.orientation.y +
                  p.orientation.z * p.orientation.z + p.orientation.w * p.orientation.w;
  return std::abs(n - 1.0f) < 1e-2f;
}

// The head's starting pose turned upright: its yaw about y, nothing else.
Pose localOrigin(const Script& script) {
  const Pose head = script.head.at(0.0);
  const Vec3f forward = head.orientation * Vec3f(0, 0, -1);
  const float yaw = std::atan2(-forward.x(), -forward.z());
  return {Quatf(Eigen::AngleAxisf(yaw, Vec3f::UnitY())), head.position};
}

bool referenceSupported(XrReferenceSpaceType t) {
  return t == XR_REFERENCE_SPACE_TYPE_VIEW || t == XR_REFERENCE_SPACE_TYPE_LOCAL || t == XR_REFERENCE_SPACE_TYPE_STAGE;
}

// The hand pose an action space follows, when its action is bound to one.
std::optional<Pose> actionPose(const Instance& in, XrSession session, const Space& space, double t) {
  const Action* action = runtime().actions.get(space.action);
  if (!action) return std::nullopt;
  const auto perSession = action->states.find(session);
  if (perSession == action->states.end()) return std::nullopt;
  const auto state = perSession->second.find(space.subactionPath);
  if (state == perSession->second.end() || state->second.sources.empty()) return std::nullopt;
  const BoundSource& src = state->second.sources.front();
  const int hand = src.userPath == "/user/hand/left" ? 0 : 1;
  const bool aim = src.sourcePath.find("/input/aim/") != std::string::npos;
  return (aim ? in.script.aim[hand] : in.script.grip[hand]).at(t);
}

// A space's pose in the world at time t; nullopt where it cannot be located.
std::optional<Pose> worldPose(const Instance& in, const Space& s, XrTime time) {
  const double t = in.scriptTime(time);
  std::optional<Pose> origin;
  if (s.isAction) origin = actionPose(in, s.session, s, t);
  else if (s.reference == XR_REFERENCE_SPACE_TYPE_VIEW) origin = in.script.head.at(t);
  else if (s.reference == XR_REFERENCE_SPACE_TYPE_LOCAL) origin = localOrigin(in.script);
  else origin = Pose{};
  if (!origin) return std::nullopt;
  return compose(*origin, s.offset);
}

constexpr XrSpaceLocationFlags kTracked = XR_SPACE_LOCATION_ORIENTATION_VALID_BIT | XR_SPACE_LOCATION_POSITION_VALID_BIT |
                                          XR_SPACE_LOCATION_ORIENTATION_TRACKED_BIT | XR_SPACE_LOCATION_POSITION_TRACKED_BIT;

}  // namespace

XrResult api::EnumerateReferenceSpaces(XrSession handle, uint32_t capacity, uint32_t* count, XrReferenceSpaceType* out) {
  auto lock = lockApi();
  if (!findSession(handle)) return XR_ERROR_HANDLE_INVALID;
  constexpr XrReferenceSpaceType kTypes[] = {XR_REFERENCE_SPACE_TYPE_VIEW, XR_REFERENCE_SPACE_TYPE_LOCAL,
                                             XR_REFERENCE_SPACE_TYPE_STAGE};
  return twoCall(capacity, count, out, 3, [&](XrReferenceSpaceType& t, uint32_t i) { t = kTypes[i]; });
}

XrResult api::CreateReferenceSpace(XrSession handle, const XrReferenceSpaceCreateInfo* info, XrSpace* out) {
  auto lock = lockApi();
  if (!findSession(handle)) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_REFERENCE_SPACE_CREATE_INFO) || !out) return XR_ERROR_VALIDATION_FAILURE;
  if (!referenceSupported(info->referenceSpaceType)) return XR_ERROR_REFERENCE_SPACE_UNSUPPORTED;
  if (!validPose(info->poseInReferenceSpace)) return XR_ERROR_POSE_INVALID;
  auto s = std::make_unique<Space>();
  s->session = handle;
  s->reference = info->referenceSpaceType;
  s->offset = toPose(info->poseInReferenceSpace);
  *out = runtime().spaces.add(std::move(s));
  return XR_SUCCESS;
}

XrResult api::GetReferenceSpaceBoundsRect(XrSession handle, XrReferenceSpaceType type, XrExtent2Df* bounds) {
  auto lock = lockApi();
  if (!findSession(handle)) return XR_ERROR_HANDLE_INVALID;
  if (!bounds) return XR_ERROR_VALIDATION_FAILURE;
  if (!referenceSupported(type)) return XR_ERROR_REFERENCE_SPACE_UNSUPPORTED;
  if (type != XR_REFERENCE_SPACE_TYPE_STAGE) {
    *bounds = {0, 0};
    return XR_SPACE_BOUNDS_UNAVAILABLE;
  }
  *bounds = {3.0f, 3.0f};
  return XR_SUCCESS;
}

XrResult api::CreateActionSpace(XrSession handle, const XrActionSpaceCreateInfo* info, XrSpace* out) {
  auto lock = lockApi();
  Session* session = findSession(handle);
  if (!session) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_ACTION_SPACE_CREATE_INFO) || !out) return XR_ERROR_VALIDATION_FAILURE;
  const Action* action = runtime().actions.get(info->action);
  if (!action) return XR_ERROR_HANDLE_INVALID;
  if (action->type != XR_ACTION_TYPE_POSE_INPUT) return XR_ERROR_ACTION_TYPE_MISMATCH;
  if (info->subactionPath != XR_NULL_PATH &&
      std::find(action->subactionPaths.begin(), action->subactionPaths.end(), info->subactionPath) ==
          action->subactionPaths.end())
    return XR_ERROR_PATH_UNSUPPORTED;
  if (!validPose(info->poseInActionSpace)) return XR_ERROR_POSE_INVALID;
  auto s = std::make_unique<Space>();
  s->session = handle;
  s->isAction = true;
  s->action = info->action;
  s->subactionPath = info->subactionPath;
  s->offset = toPose(info->poseInActionSpace);
  *out = runtime().spaces.add(std::move(s));
  return XR_SUCCESS;
}

XrResult api::DestroySpace(XrSpace handle) {
  auto lock = lockApi();
  if (!runtime().spaces.get(handle)) return XR_ERROR_HANDLE_INVALID;
  runtime().spaces.erase(handle);
  return XR_SUCCESS;
}

XrResult api::LocateSpace(XrSpace spaceHandle, XrSpace baseHandle, XrTime time, XrSpaceLocation* location) {
  auto lock = lockApi();
  const Space* space = runtime().spaces.get(spaceHandle);
  const Space* base = runtime().spaces.get(baseHandle);
  if (!space || !base) return XR_ERROR_HANDLE_INVALID;
  if (!typed(location, XR_TYPE_SPACE_LOCATION)) return XR_ERROR_VALIDATION_FAILURE;
  if (time <= 0) return XR_ERROR_TIME_INVALID;
  if (space->session != base->session) return XR_ERROR_VALIDATION_FAILURE;
  const Instance& in = *findInstance(findSession(space->session)->instance);
  const auto a = worldPose(in, *space, time);
  const auto b = worldPose(in, *base, time);
  if (auto* v = const_cast<XrSpaceVelocity*>(reinterpret_cast<const XrSpaceVelocity*>(location->next));
      v && v->type == XR_TYPE_SPACE_VELOCITY)
    v->velocityFlags = 0;
  if (!a || !b) {
    location->locationFlags = 0;
    location->pose = toXr(Pose{});
    return XR_SUCCESS;
  }
  location->locationFlags = kTracked;
  location->pose = toXr(compose(inverse(*b), *a));
  return XR_SUCCESS;
}

XrResult api::LocateViews(XrSession handle, const XrViewLocateInfo* info, XrViewState* state, uint32_t capacity,
                          uint32_t* count, XrView* views) {
  auto lock = lockApi();
  const Session* session = findSession(handle);
  if (!session) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_VIEW_LOCATE_INFO) || !typed(state, XR_TYPE_VIEW_STATE)) return XR_ERROR_VALIDATION_FAILURE;
  if (info->viewConfigurationType != XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO)
    return XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED;
  if (info->displayTime <= 0) return XR_ERROR_TIME_INVALID;
  const Space* base = runtime().spaces.get(info->space);
  if (!base) return XR_ERROR_HANDLE_INVALID;
  const Instance& in = *findInstance(session->instance);
  const auto basePose = worldPose(in, *base, info->displayTime);
  const Pose head = in.script.head.at(in.scriptTime(info->displayTime));
  if (capacity > 0 && views)
    for (uint32_t i = 0; i < std::min(capacity, 2u); ++i)
      if (views[i].type != XR_TYPE_VIEW) return XR_ERROR_VALIDATION_FAILURE;
  state->viewStateFlags = basePose ? (XR_VIEW_STATE_ORIENTATION_VALID_BIT | XR_VIEW_STATE_POSITION_VALID_BIT |
                                      XR_VIEW_STATE_ORIENTATION_TRACKED_BIT | XR_VIEW_STATE_POSITION_TRACKED_BIT)
                                   : 0;
  return twoCall(capacity, count, views, 2, [&](XrView& v, uint32_t eye) {
    const Pose eyeInHead{Quatf::Identity(), Vec3f((eye == 0 ? -0.5f : 0.5f) * kEyeSeparation, 0, 0)};
    v.pose = toXr(basePose ? compose(inverse(*basePose), compose(head, eyeInHead)) : Pose{});
    v.fov = eyeFov(in.settings, eye);
  });
}

}  // namespace mhg::xr
