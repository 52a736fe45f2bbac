// Action sets, actions, suggested bindings and their states. At attach the session takes the
// script's interaction profile where the application suggested bindings for it (else none);
// each action's state under each subaction path is fed by the sources its bindings resolve
// to, sampled from the script at each xrSyncActions.
#include <algorithm>
#include <cctype>
#include <cmath>

#include "api.h"
#include "two_call.h"

namespace mhg::xr {
namespace {

const char* const kTopLevelPaths[] = {"/user/hand/left", "/user/hand/right", "/user/head", "/user/gamepad"};

bool validName(const char* name) {
  if (!name || !*name) return false;
  for (const char* c = name; *c; ++c)
    if (!(std::islower(static_cast<unsigned char>(*c)) || std::isdigit(static_cast<unsigned char>(*c)) || *c == '-' ||
          *c == '_' || *c == '.'))
      return false;
  return true;
}

bool compatible(XrActionType type, SourceKind kind) {
  switch (type) {
    case XR_ACTION_TYPE_BOOLEAN_INPUT:
    case XR_ACTION_TYPE_FLOAT_INPUT: return kind == SourceKind::Boolean || kind == SourceKind::Float;
    case XR_ACTION_TYPE_VECTOR2F_INPUT: return kind == SourceKind::Vector2;
    case XR_ACTION_TYPE_POSE_INPUT: return kind == SourceKind::Pose;
    case XR_ACTION_TYPE_VIBRATION_OUTPUT: return kind == SourceKind::Haptic;
    default: return false;
  }
}

// Checks an action against a session for a state query; the state, or an error.
XrResult findState(XrSession session, XrAction handle, XrPath subaction, XrActionType type, ActionState** out) {
  const Session* s = findSession(session);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  Action* a = runtime().actions.get(handle);
  if (!a) return XR_ERROR_HANDLE_INVALID;
  if (a->type != type) return XR_ERROR_ACTION_TYPE_MISMATCH;
  if (std::find(s->actionSets.begin(), s->actionSets.end(), a->set) == s->actionSets.end())
    return XR_ERROR_ACTIONSET_NOT_ATTACHED;
  if (subaction != XR_NULL_PATH &&
      std::find(a->subactionPaths.begin(), a->subactionPaths.end(), subaction) == a->subactionPaths.end())
    return XR_ERROR_PATH_UNSUPPORTED;
  *out = &a->states[session][subaction];
  return XR_SUCCESS;
}

// One source's value as the action type reads it.
void sample(const Script& script, const BoundSource& src, double t, float& x, float& y, double& changedAt) {
  const Script::Sample v = script.input(src.sourcePath, t);
  x = src.axis == 1 ? v.y : v.x;
  y = src.axis < 0 ? v.y : 0.0f;
  changedAt = v.changedAt;
}

// Re-reads an action's state from its sources (the specification's combination rules:
// Boolean any, float largest magnitude, vector longest).
void update(const Instance& in, const Action& a, ActionState& st, double t) {
  const float oldX = st.x, oldY = st.y;
  const bool wasActive = st.active;
  st.active = !st.sources.empty();
  float bestX = 0, bestY = 0;
  double changedAt = -1;
  for (const BoundSource& src : st.sources) {
    float x, y;
    double at;
    sample(in.script, src, t, x, y, at);
    changedAt = std::max(changedAt, at);
    if (a.type == XR_ACTION_TYPE_BOOLEAN_INPUT) bestX = std::max(bestX, x > 0.5f ? 1.0f : 0.0f);
    else if (a.type == XR_ACTION_TYPE_FLOAT_INPUT && std::abs(x) > std::abs(bestX)) bestX = x;
    else if (a.type == XR_ACTION_TYPE_VECTOR2F_INPUT && x * x + y * y > bestX * bestX + bestY * bestY) bestX = x, bestY = y;
  }
  st.x = bestX;
  st.y = bestY;
  st.changed = wasActive && st.active && (st.x != oldX || st.y != oldY);
  if (st.changed || (st.active && !wasActive)) st.lastChange = changedAt >= 0 ? in.timeOf(changedAt) : in.epochNs;
}

std::string capitalised(const std::string& words) {
  std::string out;
  bool start = true;
  for (char c : words) {
    if (c == '/' || c == '_') {
      out += ' ';
      start = true;
    } else {
      out += start ? char(std::toupper(static_cast<unsigned char>(c))) : c;
      start = false;
    }
  }
  return out;
}

}  // namespace

XrResult api::CreateActionSet(XrInstance handle, const XrActionSetCreateInfo* info, XrActionSet* out) {
  auto lock = lockApi();
  if (!findInstance(handle)) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_ACTION_SET_CREATE_INFO) || !out) return XR_ERROR_VALIDATION_FAILURE;
  if (!validName(info->actionSetName)) return XR_ERROR_PATH_FORMAT_INVALID;
  if (!info->localizedActionSetName[0]) return XR_ERROR_LOCALIZED_NAME_INVALID;
  auto& rt = runtime();
  for (XrActionSet other : rt.actionSets.select([&](const ActionSet& s) { return s.instance == handle; })) {
    const ActionSet& o = *rt.actionSets.get(other);
    if (o.name == info->actionSetName) return XR_ERROR_NAME_DUPLICATED;
    if (o.localizedName == info->localizedActionSetName) return XR_ERROR_LOCALIZED_NAME_DUPLICATED;
  }
  auto set = std::make_unique<ActionSet>();
  set->instance = handle;
  set->name = info->actionSetName;
  set->localizedName = info->localizedActionSetName;
  set->priority = info->priority;
  *out = rt.actionSets.add(std::move(set));
  return XR_SUCCESS;
}

XrResult api::DestroyActionSet(XrActionSet handle) {
  auto lock = lockApi();
  ActionSet* set = runtime().actionSets.get(handle);
  if (!set) return XR_ERROR_HANDLE_INVALID;
  for (XrAction a : set->actions) runtime().actions.erase(a);
  runtime().actionSets.erase(handle);
  return XR_SUCCESS;
}

XrResult api::CreateAction(XrActionSet setHandle, const XrActionCreateInfo* info, XrAction* out) {
  auto lock = lockApi();
  ActionSet* set = runtime().actionSets.get(setHandle);
  if (!set) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_ACTION_CREATE_INFO) || !out) return XR_ERROR_VALIDATION_FAILURE;
  if (set->attached) return XR_ERROR_ACTIONSETS_ALREADY_ATTACHED;
  if (!validName(info->actionName)) return XR_ERROR_PATH_FORMAT_INVALID;
  if (!info->localizedActionName[0]) return XR_ERROR_LOCALIZED_NAME_INVALID;
  if (!compatible(info->actionType, SourceKind::Boolean) && !compatible(info->actionType, SourceKind::Vector2) &&
      !compatible(info->actionType, SourceKind::Pose) && !compatible(info->actionType, SourceKind::Haptic))
    return XR_ERROR_VALIDATION_FAILURE;
  for (XrAction other : set->actions) {
    const Action& o = *runtime().actions.get(other);
    if (o.name == info->actionName) return XR_ERROR_NAME_DUPLICATED;
    if (o.localizedName == info->localizedActionName) return XR_ERROR_LOCALIZED_NAME_DUPLICATED;
  }
  const Instance& in = *findInstance(set->instance);
  auto action = std::make_unique<Action>();
  for (uint32_t i = 0; i < info->countSubactionPaths; ++i) {
    const XrPath p = info->subactionPaths[i];
    const std::string* name = in.paths.name(p);
    if (!name) return XR_ERROR_PATH_INVALID;
    if (std::none_of(std::begin(kTopLevelPaths), std::end(kTopLevelPaths), [&](const char* t) { return *name == t; }) ||
        std::count(info->subactionPaths, info->subactionPaths + info->countSubactionPaths, p) > 1)
      return XR_ERROR_PATH_UNSUPPORTED;
    action->subactionPaths.push_back(p);
  }
  action->set = setHandle;
  action->name = info->actionName;
  action->localizedName = info->localizedActionName;
  action->type = info->actionType;
  *out = runtime().actions.add(std::move(action));
  set->actions.push_back(*out);
  return XR_SUCCESS;
}

XrResult api::DestroyAction(XrAction handle) {
  auto lock = lockApi();
  Action* a = runtime().actions.get(handle);
  if (!a) return XR_ERROR_HANDLE_INVALID;
  if (ActionSet* set = runtime().actionSets.get(a->set))
    set->actions.erase(std::remove(set->actions.begin(), set->actions.end(), handle), set->actions.end());
  runtime().actions.erase(handle);
  return XR_SUCCESS;
}

XrResult api::SuggestInteractionProfileBindings(XrInstance handle, const XrInteractionProfileSuggestedBinding* info) {
  auto lock = lockApi();
  Instance* in = findInstance(handle);
  if (!in) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_INTERACTION_PROFILE_SUGGESTED_BINDING) || info->countSuggestedBindings == 0 ||
      !info->suggestedBindings)
    return XR_ERROR_VALIDATION_FAILURE;
  const std::string* profileName = in->paths.name(info->interactionProfile);
  if (!profileName) return XR_ERROR_PATH_INVALID;
  const InteractionProfile* profile = findProfile(*profileName);
  if (!profile) return XR_ERROR_PATH_UNSUPPORTED;
  std::vector<Suggestion> suggestions;
  for (uint32_t i = 0; i < info->countSuggestedBindings; ++i) {
    const XrActionSuggestedBinding& b = info->suggestedBindings[i];
    const Action* a = runtime().actions.get(b.action);
    if (!a) return XR_ERROR_HANDLE_INVALID;
    const ActionSet* set = runtime().actionSets.get(a->set);
    if (set->instance != handle) return XR_ERROR_HANDLE_INVALID;
    if (set->attached) return XR_ERROR_ACTIONSETS_ALREADY_ATTACHED;
    const std::string* path = in->paths.name(b.binding);
    if (!path) return XR_ERROR_PATH_INVALID;
    const auto source = resolveBinding(*profile, *path);
    if (!source || !compatible(a->type, source->kind)) return XR_ERROR_PATH_UNSUPPORTED;
    suggestions.push_back({b.action, *source});
  }
  in->suggested[info->interactionProfile] = std::move(suggestions);  // replaces earlier ones
  return XR_SUCCESS;
}

XrResult api::AttachSessionActionSets(XrSession handle, const XrSessionActionSetsAttachInfo* info) {
  auto lock = lockApi();
  Session* s = findSession(handle);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_SESSION_ACTION_SETS_ATTACH_INFO) || info->countActionSets == 0 || !info->actionSets)
    return XR_ERROR_VALIDATION_FAILURE;
  if (s->attached) return XR_ERROR_ACTIONSETS_ALREADY_ATTACHED;
  auto& rt = runtime();
  for (uint32_t i = 0; i < info->countActionSets; ++i) {
    const ActionSet* set = rt.actionSets.get(info->actionSets[i]);
    if (!set || set->instance != s->instance) return XR_ERROR_HANDLE_INVALID;
  }
  Instance& in = *findInstance(s->instance);
  s->attached = true;
  s->actionSets.assign(info->actionSets, info->actionSets + info->countActionSets);
  const XrPath profile = in.paths.find(in.script.interactionProfile);
  s->profile = in.suggested.count(profile) ? profile : XR_NULL_PATH;
  for (XrActionSet setHandle : s->actionSets) {
    ActionSet& set = *rt.actionSets.get(setHandle);
    set.attached = true;
    for (XrAction ah : set.actions) {
      Action& a = *rt.actions.get(ah);
      auto& states = a.states[handle];
      states[XR_NULL_PATH] = {};
      for (XrPath sub : a.subactionPaths) states[sub] = {};
      if (s->profile == XR_NULL_PATH) continue;
      for (const Suggestion& sg : in.suggested[s->profile]) {
        if (sg.action != ah) continue;
        states[XR_NULL_PATH].sources.push_back(sg.source);
        for (XrPath sub : a.subactionPaths)
          if (*in.paths.name(sub) == sg.source.userPath) states[sub].sources.push_back(sg.source);
      }
    }
  }
  if (s->profile != XR_NULL_PATH) {
    XrEventDataBuffer buffer{XR_TYPE_EVENT_DATA_BUFFER};
    auto* e = reinterpret_cast<XrEventDataInteractionProfileChanged*>(&buffer);
    e->type = XR_TYPE_EVENT_DATA_INTERACTION_PROFILE_CHANGED;
    e->next = nullptr;
    e->session = handle;
    in.events.push_back(buffer);
  }
  return XR_SUCCESS;
}

XrResult api::GetCurrentInteractionProfile(XrSession handle, XrPath topLevelUserPath, XrInteractionProfileState* state) {
  auto lock = lockApi();
  const Session* s = findSession(handle);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  if (!typed(state, XR_TYPE_INTERACTION_PROFILE_STATE)) return XR_ERROR_VALIDATION_FAILURE;
  const Instance& in = *findInstance(s->instance);
  const std::string* user = in.paths.name(topLevelUserPath);
  if (!user) return XR_ERROR_PATH_INVALID;
  if (std::none_of(std::begin(kTopLevelPaths), std::end(kTopLevelPaths), [&](const char* t) { return *user == t; }))
    return XR_ERROR_PATH_UNSUPPORTED;
  if (!s->attached) return XR_ERROR_ACTIONSET_NOT_ATTACHED;
  state->interactionProfile = user->rfind("/user/hand/", 0) == 0 ? s->profile : XR_NULL_PATH;
  return XR_SUCCESS;
}

XrResult api::SyncActions(XrSession handle, const XrActionsSyncInfo* info) {
  auto lock = lockApi();
  const Session* s = findSession(handle);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_ACTIONS_SYNC_INFO) || (info->countActiveActionSets > 0 && !info->activeActionSets))
    return XR_ERROR_VALIDATION_FAILURE;
  if (!s->attached) return XR_ERROR_ACTIONSET_NOT_ATTACHED;
  std::vector<XrActionSet> active;
  for (uint32_t i = 0; i < info->countActiveActionSets; ++i) {
    const XrActiveActionSet& a = info->activeActionSets[i];
    if (!runtime().actionSets.get(a.actionSet)) return XR_ERROR_HANDLE_INVALID;
    if (std::find(s->actionSets.begin(), s->actionSets.end(), a.actionSet) == s->actionSets.end())
      return XR_ERROR_ACTIONSET_NOT_ATTACHED;
    active.push_back(a.actionSet);
  }
  const Instance& in = *findInstance(s->instance);
  const bool focused = s->state == XR_SESSION_STATE_FOCUSED;
  const double t = in.scriptTime(monotonicNs());
  for (XrActionSet setHandle : s->actionSets) {
    const bool on = focused && std::find(active.begin(), active.end(), setHandle) != active.end();
    for (XrAction ah : runtime().actionSets.get(setHandle)->actions) {
      Action& a = *runtime().actions.get(ah);
      for (auto& [sub, st] : a.states[handle]) {
        if (on) {
          update(in, a, st, t);
        } else {
          st.active = st.changed = false;
          st.x = st.y = 0;
        }
      }
    }
  }
  return focused ? XR_SUCCESS : XR_SESSION_NOT_FOCUSED;
}

namespace {

// The shared checks of the four state queries; `fill` writes the type's own fields.
template <class Out, class Fill>
XrResult readState(XrSession session, const XrActionStateGetInfo* info, Out* out, XrStructureType outType,
                   XrActionType actionType, Fill fill) {
  if (!typed(info, XR_TYPE_ACTION_STATE_GET_INFO) || !typed(out, outType)) return XR_ERROR_VALIDATION_FAILURE;
  ActionState* st = nullptr;
  if (XrResult r = findState(session, info->action, info->subactionPath, actionType, &st); XR_FAILED(r)) return r;
  fill(*st, *out);
  out->isActive = st->active;
  return XR_SUCCESS;
}

// The fields every value state has.
template <class Out>
void fillChange(const ActionState& st, Out& out) {
  out.changedSinceLastSync = st.changed;
  out.lastChangeTime = st.active ? st.lastChange : 0;
}

}  // namespace

XrResult api::GetActionStateBoolean(XrSession session, const XrActionStateGetInfo* info, XrActionStateBoolean* state) {
  auto lock = lockApi();
  return readState(session, info, state, XR_TYPE_ACTION_STATE_BOOLEAN, XR_ACTION_TYPE_BOOLEAN_INPUT,
                   [](const ActionState& st, XrActionStateBoolean& out) {
                     out.currentState = st.x > 0.5f;
                     fillChange(st, out);
                   });
}

XrResult api::GetActionStateFloat(XrSession session, const XrActionStateGetInfo* info, XrActionStateFloat* state) {
  auto lock = lockApi();
  return readState(session, info, state, XR_TYPE_ACTION_STATE_FLOAT, XR_ACTION_TYPE_FLOAT_INPUT,
                   [](const ActionState& st, XrActionStateFloat& out) {
                     out.currentState = st.x;
                     fillChange(st, out);
                   });
}

XrResult api::GetActionStateVector2f(XrSession session, const XrActionStateGetInfo* info, XrActionStateVector2f* state) {
  auto lock = lockApi();
  return readState(session, info, state, XR_TYPE_ACTION_STATE_VECTOR2F, XR_ACTION_TYPE_VECTOR2F_INPUT,
                   [](const ActionState& st, XrActionStateVector2f& out) {
                     out.currentState = {st.x, st.y};
                     fillChange(st, out);
                   });
}

XrResult api::GetActionStatePose(XrSession session, const XrActionStateGetInfo* info, XrActionStatePose* state) {
  auto lock = lockApi();
  return readState(session, info, state, XR_TYPE_ACTION_STATE_POSE, XR_ACTION_TYPE_POSE_INPUT,
                   [](const ActionState&, XrActionStatePose&) {});
}

XrResult api::EnumerateBoundSourcesForAction(XrSession handle, const XrBoundSourcesForActionEnumerateInfo* info,
                                             uint32_t capacity, uint32_t* count, XrPath* out) {
  auto lock = lockApi();
  const Session* s = findSession(handle);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_BOUND_SOURCES_FOR_ACTION_ENUMERATE_INFO)) return XR_ERROR_VALIDATION_FAILURE;
  Action* a = runtime().actions.get(info->action);
  if (!a) return XR_ERROR_HANDLE_INVALID;
  if (std::find(s->actionSets.begin(), s->actionSets.end(), a->set) == s->actionSets.end())
    return XR_ERROR_ACTIONSET_NOT_ATTACHED;
  Instance& in = *findInstance(s->instance);
  std::vector<XrPath> paths;
  for (const BoundSource& src : a->states[handle][XR_NULL_PATH].sources) {
    const XrPath p = in.paths.intern(src.axis < 0 ? src.sourcePath : src.bindingPath);
    if (std::find(paths.begin(), paths.end(), p) == paths.end()) paths.push_back(p);
  }
  return twoCall(capacity, count, out, uint32_t(paths.size()), [&](XrPath& p, uint32_t i) { p = paths[i]; });
}

XrResult api::GetInputSourceLocalizedName(XrSession handle, const XrInputSourceLocalizedNameGetInfo* info,
                                          uint32_t capacity, uint32_t* count, char* buffer) {
  auto lock = lockApi();
  const Session* s = findSession(handle);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_INPUT_SOURCE_LOCALIZED_NAME_GET_INFO) || info->whichComponents == 0)
    return XR_ERROR_VALIDATION_FAILURE;
  if (!s->attached) return XR_ERROR_ACTIONSET_NOT_ATTACHED;
  const Instance& in = *findInstance(s->instance);
  const std::string* path = in.paths.name(info->sourcePath);
  if (!path) return XR_ERROR_PATH_INVALID;
  const InteractionProfile* profile = s->profile ? findProfile(*in.paths.name(s->profile)) : nullptr;
  std::optional<BoundSource> src;
  if (profile) src = resolveBinding(*profile, *path);
  if (!src) return XR_ERROR_PATH_UNSUPPORTED;
  std::string name;
  auto add = [&](const std::string& part) { name += (name.empty() ? "" : " ") + part; };
  if (info->whichComponents & XR_INPUT_SOURCE_LOCALIZED_NAME_USER_PATH_BIT)
    add(src->userPath == "/user/hand/left" ? "Left Hand" : "Right Hand");
  if (info->whichComponents & XR_INPUT_SOURCE_LOCALIZED_NAME_INTERACTION_PROFILE_BIT) add(profile->name);
  if (info->whichComponents & XR_INPUT_SOURCE_LOCALIZED_NAME_COMPONENT_BIT) {
    std::string below = path->substr(src->userPath.size() + 1);
    for (const char* kind : {"input/", "output/"})
      if (below.rfind(kind, 0) == 0) below = below.substr(std::string(kind).size());
    add(capitalised(below));
  }
  return twoCallString(capacity, count, buffer, name);
}

XrResult api::ApplyHapticFeedback(XrSession session, const XrHapticActionInfo* info, const XrHapticBaseHeader* haptic) {
  auto lock = lockApi();
  if (!typed(info, XR_TYPE_HAPTIC_ACTION_INFO) || !typed(haptic, XR_TYPE_HAPTIC_VIBRATION))
    return XR_ERROR_VALIDATION_FAILURE;
  ActionState* st = nullptr;
  if (XrResult r = findState(session, info->action, info->subactionPath, XR_ACTION_TYPE_VIBRATION_OUTPUT, &st);
      XR_FAILED(r))
    return r;
  const Session& s = *findSession(session);
  if (s.state != XR_SESSION_STATE_FOCUSED) return XR_SESSION_NOT_FOCUSED;
  if (!st->sources.empty()) ++findInstance(s.instance)->stats.hapticPulses;
  return XR_SUCCESS;
}

XrResult api::StopHapticFeedback(XrSession session, const XrHapticActionInfo* info) {
  auto lock = lockApi();
  if (!typed(info, XR_TYPE_HAPTIC_ACTION_INFO)) return XR_ERROR_VALIDATION_FAILURE;
  ActionState* st = nullptr;
  if (XrResult r = findState(session, info->action, info->subactionPath, XR_ACTION_TYPE_VIBRATION_OUTPUT, &st);
      XR_FAILED(r))
    return r;
  return findSession(session)->state == XR_SESSION_STATE_FOCUSED ? XR_SUCCESS : XR_SESSION_NOT_FOCUSED;
}

}  // namespace mhg::xr
