#pragma once
// The runtime's objects and their handles. One mutex guards them all: every API function
// takes it for its whole call, except xrWaitFrame, which drops it while it sleeps to the next
// display tick (so other threads may call in meanwhile, as the specification allows).
#include <openxr/openxr.h>
#include <vulkan/vulkan.h>
// XR_USE_GRAPHICS_API_VULKAN and XR_USE_TIMESPEC come from the build.
#include <openxr/openxr_platform.h>

#include <atomic>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "capture.h"
#include "mhg/xr_runtime/frame_clock.h"
#include "mhg/xr_runtime/interaction_profiles.h"
#include "mhg/xr_runtime/script.h"
#include "mhg/xr_runtime/settings.h"
#include "paths.h"
#include "stats.h"
#include "vulkan_images.h"

namespace mhg::xr {

int64_t monotonicNs();  // XrTime is CLOCK_MONOTONIC in nanoseconds

inline constexpr XrSystemId kSystemId = 1;
inline constexpr const char* kRuntimeName = "mhg-xr-headless";

// Handles are numbers never reused, one counter for every kind: a destroyed handle, or one
// of another kind, is found in no table and answers XR_ERROR_HANDLE_INVALID.
uint64_t nextHandleId();

template <class Object, class Handle>
class HandleTable {
 public:
  Handle add(std::unique_ptr<Object> object) {
    const uint64_t id = nextHandleId();
    objects_.emplace(id, std::move(object));
    return reinterpret_cast<Handle>(id);
  }
  Object* get(Handle h) const {
    const auto it = objects_.find(reinterpret_cast<uint64_t>(h));
    return it == objects_.end() ? nullptr : it->second.get();
  }
  void erase(Handle h) { objects_.erase(reinterpret_cast<uint64_t>(h)); }
  // Handles of the objects `pred` picks (to destroy children with their parent).
  template <class Pred>
  std::vector<Handle> select(Pred pred) const {
    std::vector<Handle> out;
    for (const auto& [id, o] : objects_)
      if (pred(*o)) out.push_back(reinterpret_cast<Handle>(id));
    return out;
  }

 private:
  std::map<uint64_t, std::unique_ptr<Object>> objects_;  // ordered: children destroyed in creation order
};

struct Suggestion {
  XrAction action;
  BoundSource source;
};

struct Instance {
  Settings settings;
  Script script;
  int64_t epochNs = 0;  // script time 0
  PathTable paths;
  bool vulkanEnable2 = false, convertTimespec = false;
  bool graphicsRequirementsQueried = false;
  std::map<VkInstance, PFN_vkGetInstanceProcAddr> vkInstances;  // made by xrCreateVulkanInstanceKHR
  std::map<VkPhysicalDevice, VkInstance> vkPhysicalDevices;     // handed out by xrGetVulkanGraphicsDevice2KHR
  std::deque<XrEventDataBuffer> events;
  std::map<XrPath, std::vector<Suggestion>> suggested;  // by interaction profile
  Stats stats;
  uint64_t errorsAtCreation = 0;
  std::unique_ptr<CaptureWriter> capture;  // started at the first capture
  // The script's session events happen once per instance: a session made after a loss
  // does not see the loss again.
  size_t nextScriptEvent = 0;

  double scriptTime(int64_t ns) const { return double(ns - epochNs) * 1e-9; }
  XrTime timeOf(double scriptSeconds) const { return epochNs + int64_t(scriptSeconds * 1e9); }
};

struct ActionState {
  float x = 0, y = 0;
  bool active = false, changed = false;
  XrTime lastChange = 0;
  std::vector<BoundSource> sources;  // what feeds it in the current profile
};

struct Action {
  XrActionSet set;
  std::string name, localizedName;
  XrActionType type;
  std::vector<XrPath> subactionPaths;
  // Per session: state under each subaction path, XR_NULL_PATH for all of them together.
  std::map<XrSession, std::map<XrPath, ActionState>> states;
};

struct ActionSet {
  XrInstance instance;
  std::string name, localizedName;
  uint32_t priority = 0;
  bool attached = false;
  std::vector<XrAction> actions;
};

struct Session {
  XrInstance instance;
  XrSessionState state = XR_SESSION_STATE_UNKNOWN;
  bool running = false;
  bool exitRequested = false;  // by the application or the script
  std::unique_ptr<VulkanDevice> vk;
  std::optional<FrameClock> clock;
  // The frame loop: displays predicted by xrWaitFrame and not yet begun, the one begun.
  std::deque<XrTime> waited;
  std::optional<XrTime> begun;
  // Input.
  bool attached = false;
  std::vector<XrActionSet> actionSets;
  XrPath profile = XR_NULL_PATH;  // the current interaction profile of both hands
};

struct Space {
  XrSession session;
  bool isAction = false;
  XrReferenceSpaceType reference = XR_REFERENCE_SPACE_TYPE_LOCAL;
  XrAction action = XR_NULL_HANDLE;
  XrPath subactionPath = XR_NULL_PATH;
  Pose offset;  // poseInReferenceSpace / poseInActionSpace
};

struct Swapchain {
  XrSession session;
  XrSwapchainCreateInfo info;
  std::unique_ptr<SwapchainImages> images;
  std::deque<uint32_t> acquired;  // oldest first
  bool waited = false;            // the oldest acquired image has been waited for
  uint32_t nextImage = 0;
  int64_t lastReleased = -1;
};

struct Runtime {
  std::mutex mutex;
  std::atomic<uint64_t> errorsReturned{0};
  HandleTable<Instance, XrInstance> instances;
  HandleTable<Session, XrSession> sessions;
  HandleTable<Space, XrSpace> spaces;
  HandleTable<ActionSet, XrActionSet> actionSets;
  HandleTable<Action, XrAction> actions;
  HandleTable<Swapchain, XrSwapchain> swapchains;

  void destroySession(XrSession s);
  void destroyInstance(XrInstance i);
};

Runtime& runtime();

// Queues a session-state event and moves the session to it.
void setState(Instance& instance, XrSession handle, Session& session, XrSessionState state);
// Walks a running session down to STOPPING (the application's or the script's exit request).
void stopSession(Instance& instance, XrSession handle, Session& session);
// Fires the script's session events due by now.
void runScriptEvents(Instance& instance, XrSession handle, Session& session);

// Reports on stderr, prefixed with the runtime's name.
void logError(const std::string& message);
// MHG_XR_TRACE_ERRORS=1: every error result is logged with the function that returned it.
bool traceErrors();
const char* resultName(XrResult r);  // "XR_ERROR_...", nullptr for a value the headers lack

}  // namespace mhg::xr
