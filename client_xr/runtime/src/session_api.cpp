// Sessions: creation on the application's Vulkan device, and the lifecycle the specification
// draws (IDLE, READY; begin; SYNCHRONIZED, VISIBLE, FOCUSED from the frame loop; STOPPING on
// an exit request; end; IDLE, EXITING).
#include "api.h"

namespace mhg::xr {
namespace {

template <class T>
const T* findNext(const void* next, XrStructureType type) {
  for (auto* p = static_cast<const XrBaseInStructure*>(next); p; p = p->next)
    if (p->type == type) return reinterpret_cast<const T*>(p);
  return nullptr;
}

}  // namespace

XrResult api::CreateSession(XrInstance handle, const XrSessionCreateInfo* info, XrSession* out) {
  auto lock = lockApi();
  Instance* in = findInstance(handle);
  if (!in) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_SESSION_CREATE_INFO) || !out) return XR_ERROR_VALIDATION_FAILURE;
  if (info->systemId != kSystemId) return XR_ERROR_SYSTEM_INVALID;
  if (!in->vulkanEnable2) return XR_ERROR_GRAPHICS_DEVICE_INVALID;  // no graphics API enabled
  if (!in->graphicsRequirementsQueried) return XR_ERROR_GRAPHICS_REQUIREMENTS_CALL_MISSING;
  const auto* binding = findNext<XrGraphicsBindingVulkan2KHR>(info->next, XR_TYPE_GRAPHICS_BINDING_VULKAN2_KHR);
  if (!binding) return XR_ERROR_GRAPHICS_DEVICE_INVALID;
  const auto gipa = in->vkInstances.find(binding->instance);
  const auto physical = in->vkPhysicalDevices.find(binding->physicalDevice);
  if (gipa == in->vkInstances.end() || physical == in->vkPhysicalDevices.end() || physical->second != binding->instance ||
      binding->device == VK_NULL_HANDLE) {
    logError("xrCreateSession: the Vulkan binding is not the instance and physical device this runtime made and named");
    return XR_ERROR_GRAPHICS_DEVICE_INVALID;
  }
  auto session = std::make_unique<Session>();
  session->instance = handle;
  try {
    session->vk = std::make_unique<VulkanDevice>(gipa->second, binding->instance, binding->physicalDevice,
                                                 binding->device, binding->queueFamilyIndex, binding->queueIndex);
  } catch (const VulkanError& e) {
    logError(std::string("xrCreateSession: ") + e.what());
    return XR_ERROR_GRAPHICS_DEVICE_INVALID;
  }
  Session& s = *session;
  *out = runtime().sessions.add(std::move(session));
  setState(*in, *out, s, XR_SESSION_STATE_IDLE);
  setState(*in, *out, s, XR_SESSION_STATE_READY);
  return XR_SUCCESS;
}

XrResult api::DestroySession(XrSession handle) {
  auto lock = lockApi();
  if (!findSession(handle)) return XR_ERROR_HANDLE_INVALID;
  runtime().destroySession(handle);
  return XR_SUCCESS;
}

XrResult api::BeginSession(XrSession handle, const XrSessionBeginInfo* info) {
  auto lock = lockApi();
  Session* s = findSession(handle);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_SESSION_BEGIN_INFO)) return XR_ERROR_VALIDATION_FAILURE;
  if (s->running) return XR_ERROR_SESSION_RUNNING;
  if (s->state != XR_SESSION_STATE_READY) return XR_ERROR_SESSION_NOT_READY;
  if (info->primaryViewConfigurationType != XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO)
    return XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED;
  const Instance& in = *findInstance(s->instance);
  s->running = true;
  s->clock.emplace(int64_t(1e9 / in.settings.rateHz + 0.5), monotonicNs());
  s->waited.clear();
  s->begun.reset();
  return XR_SUCCESS;
}

XrResult api::EndSession(XrSession handle) {
  auto lock = lockApi();
  Session* s = findSession(handle);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  if (!s->running) return XR_ERROR_SESSION_NOT_RUNNING;
  if (s->state != XR_SESSION_STATE_STOPPING) return XR_ERROR_SESSION_NOT_STOPPING;
  Instance& in = *findInstance(s->instance);
  s->running = false;
  s->waited.clear();
  s->begun.reset();
  setState(in, handle, *s, XR_SESSION_STATE_IDLE);
  if (s->exitRequested) setState(in, handle, *s, XR_SESSION_STATE_EXITING);
  return XR_SUCCESS;
}

XrResult api::RequestExitSession(XrSession handle) {
  auto lock = lockApi();
  Session* s = findSession(handle);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  if (!s->running) return XR_ERROR_SESSION_NOT_RUNNING;
  stopSession(*findInstance(s->instance), handle, *s);
  return XR_SUCCESS;
}

}  // namespace mhg::xr
