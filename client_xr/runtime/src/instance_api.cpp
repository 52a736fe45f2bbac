// Instance-level calls: creation with the runtime's settings and script, properties, the
// system and its views, events, strings, paths and time conversion.
#include <openxr/openxr_reflection.h>

#include <cstdio>
#include <cstring>

#include "api.h"
#include "two_call.h"
#include "view_config.h"

namespace mhg::xr {
namespace {

struct Extension {
  const char* name;
  uint32_t version;
};
constexpr Extension kExtensions[] = {{XR_KHR_VULKAN_ENABLE2_EXTENSION_NAME, XR_KHR_vulkan_enable2_SPEC_VERSION},
                                     {XR_KHR_CONVERT_TIMESPEC_TIME_EXTENSION_NAME, XR_KHR_convert_timespec_time_SPEC_VERSION}};

// Session events the script has made due, for every session of the instance.
void runAllScriptEvents(XrInstance handle, Instance& in) {
  auto& rt = runtime();
  for (XrSession s : rt.sessions.select([&](const Session& s) { return s.instance == handle; }))
    runScriptEvents(in, s, *rt.sessions.get(s));
}

}  // namespace

XrResult api::EnumerateApiLayerProperties(uint32_t capacity, uint32_t* count, XrApiLayerProperties*) {
  if (!count) return XR_ERROR_VALIDATION_FAILURE;
  *count = 0;
  (void)capacity;
  return XR_SUCCESS;
}

XrResult api::EnumerateInstanceExtensionProperties(const char* layerName, uint32_t capacity, uint32_t* count,
                                                   XrExtensionProperties* out) {
  if (layerName) return XR_ERROR_API_LAYER_NOT_PRESENT;
  return twoCall(capacity, count, out, uint32_t(std::size(kExtensions)), [](XrExtensionProperties& p, uint32_t i) {
    copyName(p.extensionName, kExtensions[i].name);
    p.extensionVersion = kExtensions[i].version;
  });
}

XrResult api::CreateInstance(const XrInstanceCreateInfo* info, XrInstance* out) {
  if (!typed(info, XR_TYPE_INSTANCE_CREATE_INFO) || !out) return XR_ERROR_VALIDATION_FAILURE;
  if (XR_VERSION_MAJOR(info->applicationInfo.apiVersion) != 1) return XR_ERROR_API_VERSION_UNSUPPORTED;
  if (info->applicationInfo.applicationName[0] == '\0') return XR_ERROR_NAME_INVALID;
  if (info->enabledApiLayerCount > 0) return XR_ERROR_API_LAYER_NOT_PRESENT;  // the loader runs layers, not us
  auto in = std::make_unique<Instance>();
  for (uint32_t i = 0; i < info->enabledExtensionCount; ++i) {
    const std::string name = info->enabledExtensionNames[i];
    if (name == XR_KHR_VULKAN_ENABLE2_EXTENSION_NAME) in->vulkanEnable2 = true;
    else if (name == XR_KHR_CONVERT_TIMESPEC_TIME_EXTENSION_NAME) in->convertTimespec = true;
    else return XR_ERROR_EXTENSION_NOT_PRESENT;
  }
  try {
    in->settings = readSettings();
    checkOutputs(in->settings);
    in->script = in->settings.scriptPath.empty() ? defaultScript() : loadScript(in->settings.scriptPath);
  } catch (const std::exception& e) {
    logError(std::string("cannot start: ") + e.what());
    return XR_ERROR_INITIALIZATION_FAILED;
  }
  in->epochNs = monotonicNs();
  in->errorsAtCreation = runtime().errorsReturned;
  auto lock = lockApi();
  *out = runtime().instances.add(std::move(in));
  return XR_SUCCESS;
}

XrResult api::DestroyInstance(XrInstance handle) {
  auto lock = lockApi();
  Instance* in = findInstance(handle);
  if (!in) return XR_ERROR_HANDLE_INVALID;
  if (in->capture) {
    in->capture->finish();
    in->stats.imagesCaptured = in->capture->written();
  }
  if (!in->settings.statsPath.empty()) {
    in->stats.errorsReturned = runtime().errorsReturned - in->errorsAtCreation;
    try {
      writeStats(in->settings.statsPath, in->stats);
    } catch (const std::exception& e) {
      logError(e.what());
    }
  }
  runtime().destroyInstance(handle);
  return XR_SUCCESS;
}

XrResult api::GetInstanceProperties(XrInstance handle, XrInstanceProperties* p) {
  auto lock = lockApi();
  if (!findInstance(handle)) return XR_ERROR_HANDLE_INVALID;
  if (!typed(p, XR_TYPE_INSTANCE_PROPERTIES)) return XR_ERROR_VALIDATION_FAILURE;
  p->runtimeVersion = XR_MAKE_VERSION(0, 1, 0);
  copyName(p->runtimeName, kRuntimeName);
  return XR_SUCCESS;
}

XrResult api::PollEvent(XrInstance handle, XrEventDataBuffer* event) {
  auto lock = lockApi();
  Instance* in = findInstance(handle);
  if (!in) return XR_ERROR_HANDLE_INVALID;
  if (!typed(event, XR_TYPE_EVENT_DATA_BUFFER)) return XR_ERROR_VALIDATION_FAILURE;
  runAllScriptEvents(handle, *in);
  if (in->events.empty()) return XR_EVENT_UNAVAILABLE;
  std::memcpy(event, &in->events.front(), sizeof(XrEventDataBuffer));
  in->events.pop_front();
  return XR_SUCCESS;
}

XrResult api::ResultToString(XrInstance handle, XrResult value, char buffer[XR_MAX_RESULT_STRING_SIZE]) {
  {
    auto lock = lockApi();
    if (!findInstance(handle)) return XR_ERROR_HANDLE_INVALID;
  }
  if (!buffer) return XR_ERROR_VALIDATION_FAILURE;
  if (const char* name = resultName(value)) std::snprintf(buffer, XR_MAX_RESULT_STRING_SIZE, "%s", name);
  else std::snprintf(buffer, XR_MAX_RESULT_STRING_SIZE, "XR_UNKNOWN_%s_%d", value >= 0 ? "SUCCESS" : "FAILURE", int(value));
  return XR_SUCCESS;
}

XrResult api::StructureTypeToString(XrInstance handle, XrStructureType value, char buffer[XR_MAX_STRUCTURE_NAME_SIZE]) {
  {
    auto lock = lockApi();
    if (!findInstance(handle)) return XR_ERROR_HANDLE_INVALID;
  }
  if (!buffer) return XR_ERROR_VALIDATION_FAILURE;
  switch (value) {
#define MHG_XR_TYPE_CASE(name, v) \
  case name:                      \
    std::snprintf(buffer, XR_MAX_STRUCTURE_NAME_SIZE, "%s", #name);  \
    return XR_SUCCESS;
    XR_LIST_ENUM_XrStructureType(MHG_XR_TYPE_CASE)
#undef MHG_XR_TYPE_CASE
    default:
      std::snprintf(buffer, XR_MAX_STRUCTURE_NAME_SIZE, "XR_UNKNOWN_STRUCTURE_TYPE_%d", int(value));
      return XR_SUCCESS;
  }
}

XrResult api::GetSystem(XrInstance handle, const XrSystemGetInfo* info, XrSystemId* id) {
  auto lock = lockApi();
  if (!findInstance(handle)) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_SYSTEM_GET_INFO) || !id) return XR_ERROR_VALIDATION_FAILURE;
  if (info->formFactor == XR_FORM_FACTOR_HANDHELD_DISPLAY) return XR_ERROR_FORM_FACTOR_UNSUPPORTED;
  if (info->formFactor != XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY) return XR_ERROR_VALIDATION_FAILURE;
  *id = kSystemId;
  return XR_SUCCESS;
}

XrResult api::GetSystemProperties(XrInstance handle, XrSystemId system, XrSystemProperties* p) {
  auto lock = lockApi();
  if (!findInstance(handle)) return XR_ERROR_HANDLE_INVALID;
  if (system != kSystemId) return XR_ERROR_SYSTEM_INVALID;
  if (!typed(p, XR_TYPE_SYSTEM_PROPERTIES)) return XR_ERROR_VALIDATION_FAILURE;
  p->systemId = kSystemId;
  p->vendorId = 0;
  copyName(p->systemName, "mhg headless HMD");
  p->graphicsProperties.maxSwapchainImageWidth = kMaxViewSize;
  p->graphicsProperties.maxSwapchainImageHeight = kMaxViewSize;
  p->graphicsProperties.maxLayerCount = XR_MIN_COMPOSITION_LAYERS_SUPPORTED;
  p->trackingProperties.orientationTracking = XR_TRUE;
  p->trackingProperties.positionTracking = XR_TRUE;
  return XR_SUCCESS;
}

XrResult api::EnumerateEnvironmentBlendModes(XrInstance handle, XrSystemId system, XrViewConfigurationType type,
                                             uint32_t capacity, uint32_t* count, XrEnvironmentBlendMode* out) {
  auto lock = lockApi();
  if (!findInstance(handle)) return XR_ERROR_HANDLE_INVALID;
  if (system != kSystemId) return XR_ERROR_SYSTEM_INVALID;
  if (type != XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO) return XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED;
  return twoCall(capacity, count, out, 1, [](XrEnvironmentBlendMode& m, uint32_t) { m = XR_ENVIRONMENT_BLEND_MODE_OPAQUE; });
}

XrResult api::EnumerateViewConfigurations(XrInstance handle, XrSystemId system, uint32_t capacity, uint32_t* count,
                                          XrViewConfigurationType* out) {
  auto lock = lockApi();
  if (!findInstance(handle)) return XR_ERROR_HANDLE_INVALID;
  if (system != kSystemId) return XR_ERROR_SYSTEM_INVALID;
  return twoCall(capacity, count, out, 1,
                 [](XrViewConfigurationType& t, uint32_t) { t = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO; });
}

XrResult api::GetViewConfigurationProperties(XrInstance handle, XrSystemId system, XrViewConfigurationType type,
                                             XrViewConfigurationProperties* p) {
  auto lock = lockApi();
  if (!findInstance(handle)) return XR_ERROR_HANDLE_INVALID;
  if (system != kSystemId) return XR_ERROR_SYSTEM_INVALID;
  if (type != XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO) return XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED;
  if (!typed(p, XR_TYPE_VIEW_CONFIGURATION_PROPERTIES)) return XR_ERROR_VALIDATION_FAILURE;
  p->viewConfigurationType = type;
  p->fovMutable = XR_FALSE;
  return XR_SUCCESS;
}

XrResult api::EnumerateViewConfigurationViews(XrInstance handle, XrSystemId system, XrViewConfigurationType type,
                                              uint32_t capacity, uint32_t* count, XrViewConfigurationView* out) {
  auto lock = lockApi();
  const Instance* in = findInstance(handle);
  if (!in) return XR_ERROR_HANDLE_INVALID;
  if (system != kSystemId) return XR_ERROR_SYSTEM_INVALID;
  if (type != XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO) return XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED;
  if (capacity > 0 && out)
    for (uint32_t i = 0; i < std::min(capacity, 2u); ++i)
      if (out[i].type != XR_TYPE_VIEW_CONFIGURATION_VIEW) return XR_ERROR_VALIDATION_FAILURE;
  return twoCall(capacity, count, out, 2, [&](XrViewConfigurationView& v, uint32_t) {
    v.recommendedImageRectWidth = in->settings.viewWidth;
    v.recommendedImageRectHeight = in->settings.viewHeight;
    v.maxImageRectWidth = kMaxViewSize;
    v.maxImageRectHeight = kMaxViewSize;
    v.recommendedSwapchainSampleCount = 1;
    v.maxSwapchainSampleCount = 1;
  });
}

XrResult api::StringToPath(XrInstance handle, const char* text, XrPath* path) {
  auto lock = lockApi();
  Instance* in = findInstance(handle);
  if (!in) return XR_ERROR_HANDLE_INVALID;
  if (!text || !path) return XR_ERROR_VALIDATION_FAILURE;
  if (!wellFormedPath(text)) return XR_ERROR_PATH_FORMAT_INVALID;
  *path = in->paths.intern(text);
  return XR_SUCCESS;
}

XrResult api::PathToString(XrInstance handle, XrPath path, uint32_t capacity, uint32_t* count, char* buffer) {
  auto lock = lockApi();
  const Instance* in = findInstance(handle);
  if (!in) return XR_ERROR_HANDLE_INVALID;
  const std::string* name = in->paths.name(path);
  if (!name) return XR_ERROR_PATH_INVALID;
  return twoCallString(capacity, count, buffer, *name);
}

XrResult api::ConvertTimespecTimeToTimeKHR(XrInstance handle, const struct timespec* ts, XrTime* time) {
  auto lock = lockApi();
  if (!findInstance(handle)) return XR_ERROR_HANDLE_INVALID;
  if (!ts || !time) return XR_ERROR_VALIDATION_FAILURE;
  if (ts->tv_sec < 0 || ts->tv_nsec < 0 || ts->tv_nsec >= 1000000000) return XR_ERROR_TIME_INVALID;
  *time = XrTime(ts->tv_sec) * 1000000000 + ts->tv_nsec;
  return XR_SUCCESS;
}

XrResult api::ConvertTimeToTimespecTimeKHR(XrInstance handle, XrTime time, struct timespec* ts) {
  auto lock = lockApi();
  if (!findInstance(handle)) return XR_ERROR_HANDLE_INVALID;
  if (!ts) return XR_ERROR_VALIDATION_FAILURE;
  if (time <= 0) return XR_ERROR_TIME_INVALID;
  ts->tv_sec = time / 1000000000;
  ts->tv_nsec = time % 1000000000;
  return XR_SUCCESS;
}

}  // namespace mhg::xr
