#pragma once
// An OpenXR application for the runtime tests, through the real loader: an instance with
// XR_KHR_vulkan_enable2, the Vulkan instance and device the runtime makes, a session on
// lavapipe, and helpers for the frame loop and events. The environment (XR_RUNTIME_JSON and
// the MHG_XR_* settings) is set per application, so each test picks its own.
#include <openxr/openxr.h>
#include <vulkan/vulkan.h>
#define XR_USE_GRAPHICS_API_VULKAN 1
#define XR_USE_TIMESPEC 1
#include <openxr/openxr_platform.h>

#include <cstdlib>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace mhg::test {

inline void xrCheck(XrResult r, const char* what) {
  if (XR_FAILED(r)) throw std::runtime_error(std::string(what) + " failed: " + std::to_string(r));
}

template <class T>
T xrFunction(XrInstance instance, const char* name) {
  PFN_xrVoidFunction f = nullptr;
  xrCheck(xrGetInstanceProcAddr(instance, name, &f), name);
  return reinterpret_cast<T>(f);
}

struct XrAppOptions {
  std::map<std::string, std::string> env;  // MHG_XR_* for this application
  bool queryGraphicsRequirements = true;
  bool makeVulkan = true;  // else the test makes it (and the session) itself
  bool createSession = true;
};

// A colour swapchain of `width` x `height` images.
inline XrSwapchain makeSwapchain(XrSession session, int64_t format, uint32_t width, uint32_t height) {
  XrSwapchainCreateInfo info{XR_TYPE_SWAPCHAIN_CREATE_INFO};
  info.usageFlags = XR_SWAPCHAIN_USAGE_COLOR_ATTACHMENT_BIT;
  info.format = format;
  info.sampleCount = 1;
  info.width = width;
  info.height = height;
  info.faceCount = info.arraySize = info.mipCount = 1;
  XrSwapchain sc = XR_NULL_HANDLE;
  xrCheck(xrCreateSwapchain(session, &info, &sc), "xrCreateSwapchain");
  return sc;
}

inline XrAppOptions withEnv(std::map<std::string, std::string> env) {
  XrAppOptions o;
  o.env = std::move(env);
  return o;
}

class XrApp {
 public:
  explicit XrApp(const XrAppOptions& options = {}) {
    for (const char* name : {"MHG_XR_RATE_HZ", "MHG_XR_VIEW_SIZE", "MHG_XR_SCRIPT", "MHG_XR_CAPTURE_DIR",
                             "MHG_XR_CAPTURE_EVERY", "MHG_XR_STATS"})
      unsetenv(name);
    setenv("XR_RUNTIME_JSON", MHG_XR_RUNTIME_JSON, 1);
    for (const auto& [k, v] : options.env) setenv(k.c_str(), v.c_str(), 1);

    const char* extensions[] = {XR_KHR_VULKAN_ENABLE2_EXTENSION_NAME, XR_KHR_CONVERT_TIMESPEC_TIME_EXTENSION_NAME};
    XrInstanceCreateInfo ci{XR_TYPE_INSTANCE_CREATE_INFO};
    std::strcpy(ci.applicationInfo.applicationName, "mhg_xr_tests");
    ci.applicationInfo.apiVersion = XR_CURRENT_API_VERSION;
    ci.enabledExtensionCount = 2;
    ci.enabledExtensionNames = extensions;
    createResult = xrCreateInstance(&ci, &instance);
    if (XR_FAILED(createResult)) return;
    XrSystemGetInfo sgi{XR_TYPE_SYSTEM_GET_INFO};
    sgi.formFactor = XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY;
    xrCheck(xrGetSystem(instance, &sgi, &system), "xrGetSystem");
    if (options.queryGraphicsRequirements) {
      XrGraphicsRequirementsVulkan2KHR req{XR_TYPE_GRAPHICS_REQUIREMENTS_VULKAN2_KHR};
      xrCheck(xrFunction<PFN_xrGetVulkanGraphicsRequirements2KHR>(instance, "xrGetVulkanGraphicsRequirements2KHR")(
                  instance, system, &req),
              "xrGetVulkanGraphicsRequirements2KHR");
    }
    if (!options.makeVulkan) return;
    makeVulkan();
    ownsVulkan_ = true;
    if (options.createSession) sessionResult = createSession();
  }
  ~XrApp() {
    destroySession();
    if (instance) xrDestroyInstance(instance);
    if (!ownsVulkan_) return;
    if (device) reinterpret_cast<PFN_vkDestroyDevice>(vkGetDeviceProcAddr(device, "vkDestroyDevice"))(device, nullptr);
    if (vkInstance) vkDestroyInstance(vkInstance, nullptr);
  }
  // Before the Vulkan device the session was made on goes.
  void destroySession() {
    if (session) xrDestroySession(session);
    session = XR_NULL_HANDLE;
  }
  XrApp(const XrApp&) = delete;
  XrApp& operator=(const XrApp&) = delete;

  XrResult createSession() {
    XrGraphicsBindingVulkan2KHR binding{XR_TYPE_GRAPHICS_BINDING_VULKAN2_KHR};
    binding.instance = vkInstance;
    binding.physicalDevice = physical;
    binding.device = device;
    binding.queueFamilyIndex = queueFamily;
    binding.queueIndex = 0;
    XrSessionCreateInfo sci{XR_TYPE_SESSION_CREATE_INFO};
    sci.next = &binding;
    sci.systemId = system;
    return xrCreateSession(instance, &sci, &session);
  }

  // Session states from the events queued so far (other events are dropped).
  std::vector<XrSessionState> pollStates() {
    std::vector<XrSessionState> states;
    for (;;) {
      XrEventDataBuffer e{XR_TYPE_EVENT_DATA_BUFFER};
      if (xrPollEvent(instance, &e) != XR_SUCCESS) return states;
      if (e.type == XR_TYPE_EVENT_DATA_SESSION_STATE_CHANGED)
        states.push_back(reinterpret_cast<XrEventDataSessionStateChanged&>(e).state);
    }
  }

  XrResult begin() {
    XrSessionBeginInfo bi{XR_TYPE_SESSION_BEGIN_INFO};
    bi.primaryViewConfigurationType = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
    return xrBeginSession(session, &bi);
  }

  // One frame with no layers; returns the predicted display time.
  XrTime emptyFrame() {
    XrFrameState fs{XR_TYPE_FRAME_STATE};
    xrCheck(xrWaitFrame(session, nullptr, &fs), "xrWaitFrame");
    xrCheck(xrBeginFrame(session, nullptr), "xrBeginFrame");
    XrFrameEndInfo end{XR_TYPE_FRAME_END_INFO};
    end.displayTime = fs.predictedDisplayTime;
    end.environmentBlendMode = XR_ENVIRONMENT_BLEND_MODE_OPAQUE;
    xrCheck(xrEndFrame(session, &end), "xrEndFrame");
    return fs.predictedDisplayTime;
  }

  XrSpace referenceSpace(XrReferenceSpaceType type) {
    XrReferenceSpaceCreateInfo info{XR_TYPE_REFERENCE_SPACE_CREATE_INFO};
    info.referenceSpaceType = type;
    info.poseInReferenceSpace.orientation.w = 1;
    XrSpace space = XR_NULL_HANDLE;
    xrCheck(xrCreateReferenceSpace(session, &info, &space), "xrCreateReferenceSpace");
    return space;
  }

  XrPath path(const char* text) {
    XrPath p = XR_NULL_PATH;
    xrCheck(xrStringToPath(instance, text, &p), text);
    return p;
  }

  XrTime now() {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    XrTime t = 0;
    xrCheck(xrFunction<PFN_xrConvertTimespecTimeToTimeKHR>(instance, "xrConvertTimespecTimeToTimeKHR")(instance, &ts, &t),
            "xrConvertTimespecTimeToTimeKHR");
    return t;
  }

  XrResult createResult = XR_ERROR_RUNTIME_FAILURE;
  XrResult sessionResult = XR_ERROR_RUNTIME_FAILURE;
  XrInstance instance = XR_NULL_HANDLE;
  XrSystemId system = XR_NULL_SYSTEM_ID;
  XrSession session = XR_NULL_HANDLE;
  VkInstance vkInstance = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  uint32_t queueFamily = 0;

 private:
  bool ownsVulkan_ = false;

  void makeVulkan() {
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.apiVersion = VK_API_VERSION_1_1;
    VkInstanceCreateInfo vci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    vci.pApplicationInfo = &app;
    XrVulkanInstanceCreateInfoKHR xci{XR_TYPE_VULKAN_INSTANCE_CREATE_INFO_KHR};
    xci.systemId = system;
    xci.pfnGetInstanceProcAddr = &vkGetInstanceProcAddr;
    xci.vulkanCreateInfo = &vci;
    VkResult vr = VK_ERROR_UNKNOWN;
    xrCheck(xrFunction<PFN_xrCreateVulkanInstanceKHR>(instance, "xrCreateVulkanInstanceKHR")(instance, &xci, &vkInstance, &vr),
            "xrCreateVulkanInstanceKHR");
    if (vr != VK_SUCCESS) throw std::runtime_error("vkCreateInstance failed");
    XrVulkanGraphicsDeviceGetInfoKHR gi{XR_TYPE_VULKAN_GRAPHICS_DEVICE_GET_INFO_KHR};
    gi.systemId = system;
    gi.vulkanInstance = vkInstance;
    xrCheck(xrFunction<PFN_xrGetVulkanGraphicsDevice2KHR>(instance, "xrGetVulkanGraphicsDevice2KHR")(instance, &gi, &physical),
            "xrGetVulkanGraphicsDevice2KHR");
    uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &n, nullptr);
    std::vector<VkQueueFamilyProperties> families(n);
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &n, families.data());
    for (uint32_t i = 0; i < n; ++i)
      if (families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) {
        queueFamily = i;
        break;
      }
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo q{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    q.queueFamilyIndex = queueFamily;
    q.queueCount = 1;
    q.pQueuePriorities = &priority;
    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &q;
    XrVulkanDeviceCreateInfoKHR xdi{XR_TYPE_VULKAN_DEVICE_CREATE_INFO_KHR};
    xdi.systemId = system;
    xdi.pfnGetInstanceProcAddr = &vkGetInstanceProcAddr;
    xdi.vulkanPhysicalDevice = physical;
    xdi.vulkanCreateInfo = &dci;
    xrCheck(xrFunction<PFN_xrCreateVulkanDeviceKHR>(instance, "xrCreateVulkanDeviceKHR")(instance, &xdi, &device, &vr),
            "xrCreateVulkanDeviceKHR");
    if (vr != VK_SUCCESS) throw std::runtime_error("vkCreateDevice failed");
  }
};

struct Controller {
  XrActionSet set = XR_NULL_HANDLE;
  XrAction trigger = XR_NULL_HANDLE, grip = XR_NULL_HANDLE;
  XrSpace gripSpace = XR_NULL_HANDLE;
  XrPath right = XR_NULL_PATH;
};

// A Touch-bound trigger and grip pose on both hands, attached to the session.
inline Controller touchController(XrApp& app) {
  Controller c;
  XrActionSetCreateInfo setInfo{XR_TYPE_ACTION_SET_CREATE_INFO};
  std::strcpy(setInfo.actionSetName, "main");
  std::strcpy(setInfo.localizedActionSetName, "Main");
  xrCheck(xrCreateActionSet(app.instance, &setInfo, &c.set), "xrCreateActionSet");
  XrPath hands[2] = {app.path("/user/hand/left"), app.path("/user/hand/right")};
  c.right = hands[1];
  auto action = [&](const char* name, XrActionType type) {
    XrActionCreateInfo ai{XR_TYPE_ACTION_CREATE_INFO};
    ai.actionType = type;
    std::strcpy(ai.actionName, name);
    std::strcpy(ai.localizedActionName, name);
    ai.countSubactionPaths = 2;
    ai.subactionPaths = hands;
    XrAction a = XR_NULL_HANDLE;
    xrCheck(xrCreateAction(c.set, &ai, &a), "xrCreateAction");
    return a;
  };
  c.trigger = action("trigger", XR_ACTION_TYPE_BOOLEAN_INPUT);
  c.grip = action("grip", XR_ACTION_TYPE_POSE_INPUT);
  XrActionSuggestedBinding b[] = {{c.trigger, app.path("/user/hand/right/input/trigger/value")},
                                  {c.trigger, app.path("/user/hand/left/input/trigger")},
                                  {c.grip, app.path("/user/hand/left/input/grip/pose")},
                                  {c.grip, app.path("/user/hand/right/input/grip/pose")}};
  XrInteractionProfileSuggestedBinding s{XR_TYPE_INTERACTION_PROFILE_SUGGESTED_BINDING};
  s.interactionProfile = app.path("/interaction_profiles/oculus/touch_controller");
  s.countSuggestedBindings = 4;
  s.suggestedBindings = b;
  xrCheck(xrSuggestInteractionProfileBindings(app.instance, &s), "xrSuggestInteractionProfileBindings");
  XrSessionActionSetsAttachInfo attach{XR_TYPE_SESSION_ACTION_SETS_ATTACH_INFO};
  attach.countActionSets = 1;
  attach.actionSets = &c.set;
  xrCheck(xrAttachSessionActionSets(app.session, &attach), "xrAttachSessionActionSets");
  XrActionSpaceCreateInfo si{XR_TYPE_ACTION_SPACE_CREATE_INFO};
  si.action = c.grip;
  si.subactionPath = c.right;
  si.poseInActionSpace.orientation.w = 1;
  xrCheck(xrCreateActionSpace(app.session, &si, &c.gripSpace), "xrCreateActionSpace");
  return c;
}

}  // namespace mhg::test
