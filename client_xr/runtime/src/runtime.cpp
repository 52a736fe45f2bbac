#include "runtime.h"

#include <time.h>

#include <openxr/openxr_reflection.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace mhg::xr {

int64_t monotonicNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

uint64_t nextHandleId() {
  static std::atomic<uint64_t> next{0x1000};
  return next++;
}

Runtime& runtime() {
  // Never destroyed: an application that exits without xrDestroyInstance has often destroyed
  // its Vulkan device already, which the runtime's objects would touch at exit.
  static Runtime* r = new Runtime;
  return *r;
}

void logError(const std::string& message) { std::fprintf(stderr, "[%s] %s\n", kRuntimeName, message.c_str()); }

bool traceErrors() {
  static const bool on = [] {
    const char* v = std::getenv("MHG_XR_TRACE_ERRORS");
    return v && std::strcmp(v, "0") != 0 && *v;
  }();
  return on;
}

const char* resultName(XrResult r) {
  switch (r) {
#define MHG_XR_RESULT_CASE(name, value) \
  case name:                            \
    return #name;
    XR_LIST_ENUM_XrResult(MHG_XR_RESULT_CASE)
#undef MHG_XR_RESULT_CASE
    default: return nullptr;
  }
}

void Runtime::destroySession(XrSession handle) {
  for (XrSwapchain sc : swapchains.select([&](const Swapchain& s) { return s.session == handle; })) swapchains.erase(sc);
  for (XrSpace sp : spaces.select([&](const Space& s) { return s.session == handle; })) spaces.erase(sp);
  for (XrAction a : actions.select([](const Action&) { return true; })) actions.get(a)->states.erase(handle);
  sessions.erase(handle);
}

void Runtime::destroyInstance(XrInstance handle) {
  for (XrSession s : sessions.select([&](const Session& s) { return s.instance == handle; })) destroySession(s);
  for (XrActionSet set : actionSets.select([&](const ActionSet& s) { return s.instance == handle; })) {
    for (XrAction a : actionSets.get(set)->actions) actions.erase(a);
    actionSets.erase(set);
  }
  instances.erase(handle);
}

void setState(Instance& instance, XrSession handle, Session& session, XrSessionState state) {
  session.state = state;
  XrEventDataBuffer buffer{XR_TYPE_EVENT_DATA_BUFFER};
  auto* e = reinterpret_cast<XrEventDataSessionStateChanged*>(&buffer);
  e->type = XR_TYPE_EVENT_DATA_SESSION_STATE_CHANGED;
  e->next = nullptr;
  e->session = handle;
  e->state = state;
  e->time = monotonicNs();
  instance.events.push_back(buffer);
}

void stopSession(Instance& instance, XrSession handle, Session& session) {
  session.exitRequested = true;
  if (session.state == XR_SESSION_STATE_FOCUSED) setState(instance, handle, session, XR_SESSION_STATE_VISIBLE);
  if (session.state == XR_SESSION_STATE_VISIBLE || session.state == XR_SESSION_STATE_READY)
    setState(instance, handle, session, XR_SESSION_STATE_SYNCHRONIZED);
  if (session.state == XR_SESSION_STATE_SYNCHRONIZED) setState(instance, handle, session, XR_SESSION_STATE_STOPPING);
}

void runScriptEvents(Instance& instance, XrSession handle, Session& session) {
  const double now = instance.scriptTime(monotonicNs());
  const auto& events = instance.script.events;
  while (instance.nextScriptEvent < events.size() && events[instance.nextScriptEvent].t <= now) {
    const EventKey& e = events[instance.nextScriptEvent];
    if (e.kind == ScriptEvent::ExitRequest) {
      if (!session.running) return;  // held until the session runs
      if (!session.exitRequested) stopSession(instance, handle, session);
    } else {
      setState(instance, handle, session, XR_SESSION_STATE_LOSS_PENDING);
    }
    ++instance.nextScriptEvent;
  }
}

}  // namespace mhg::xr
