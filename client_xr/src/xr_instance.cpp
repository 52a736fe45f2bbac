#include "xr_instance.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstring>

namespace mhg::xr {

Instance::Instance(const std::string& applicationName) {
  const char* extensions[] = {XR_KHR_VULKAN_ENABLE2_EXTENSION_NAME, XR_KHR_CONVERT_TIMESPEC_TIME_EXTENSION_NAME};
  XrInstanceCreateInfo ci{XR_TYPE_INSTANCE_CREATE_INFO};
  std::strncpy(ci.applicationInfo.applicationName, applicationName.c_str(), XR_MAX_APPLICATION_NAME_SIZE - 1);
  std::strncpy(ci.applicationInfo.engineName, "mhg", XR_MAX_ENGINE_NAME_SIZE - 1);
  ci.applicationInfo.apiVersion = XR_MAKE_VERSION(1, 0, 0);
  ci.enabledExtensionCount = 2;
  ci.enabledExtensionNames = extensions;
  check(xrCreateInstance(&ci, &instance_), "xrCreateInstance");
  try {
    XrInstanceProperties props{XR_TYPE_INSTANCE_PROPERTIES};
    check(xrGetInstanceProperties(instance_, &props), "xrGetInstanceProperties");
    runtimeName_ = props.runtimeName;
    XrSystemGetInfo sgi{XR_TYPE_SYSTEM_GET_INFO};
    sgi.formFactor = XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY;
    check(xrGetSystem(instance_, &sgi, &system_), "xrGetSystem (a head-mounted display)");
    XrSystemProperties sys{XR_TYPE_SYSTEM_PROPERTIES};
    check(xrGetSystemProperties(instance_, system_, &sys), "xrGetSystemProperties");
    systemName_ = sys.systemName;
    toTimespec_ = function<PFN_xrConvertTimeToTimespecTimeKHR>(instance_, "xrConvertTimeToTimespecTimeKHR");
    fromTimespec_ = function<PFN_xrConvertTimespecTimeToTimeKHR>(instance_, "xrConvertTimespecTimeToTimeKHR");
  } catch (...) {
    xrDestroyInstance(instance_);
    throw;
  }
  spdlog::info("OpenXR runtime '{}', system '{}'", runtimeName_, systemName_);
}

Instance::~Instance() { xrDestroyInstance(instance_); }

bool Instance::findSystem() {
  XrSystemGetInfo sgi{XR_TYPE_SYSTEM_GET_INFO};
  sgi.formFactor = XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY;
  const XrResult r = xrGetSystem(instance_, &sgi, &system_);
  if (r == XR_ERROR_FORM_FACTOR_UNAVAILABLE) return false;
  check(r, "xrGetSystem (a head-mounted display)");
  return true;
}

render::ContextOptions Instance::vulkanOptions(bool validation) const {
  XrGraphicsRequirementsVulkan2KHR req{XR_TYPE_GRAPHICS_REQUIREMENTS_VULKAN2_KHR};
  check(function<PFN_xrGetVulkanGraphicsRequirements2KHR>(instance_, "xrGetVulkanGraphicsRequirements2KHR")(
            instance_, system_, &req),
        "xrGetVulkanGraphicsRequirements2KHR");
  render::ContextOptions co;
  co.validation = validation;
  const XrInstance instance = instance_;
  const XrSystemId system = system_;
  co.createInstance = [instance, system](const VkInstanceCreateInfo& vci) {
    XrVulkanInstanceCreateInfoKHR info{XR_TYPE_VULKAN_INSTANCE_CREATE_INFO_KHR};
    info.systemId = system;
    info.pfnGetInstanceProcAddr = &vkGetInstanceProcAddr;
    info.vulkanCreateInfo = &vci;
    VkInstance out = VK_NULL_HANDLE;
    VkResult vr = VK_ERROR_UNKNOWN;
    check(function<PFN_xrCreateVulkanInstanceKHR>(instance, "xrCreateVulkanInstanceKHR")(instance, &info, &out, &vr),
          "xrCreateVulkanInstanceKHR");
    return vr == VK_SUCCESS ? out : VK_NULL_HANDLE;
  };
  co.pickPhysicalDevice = [instance, system](VkInstance vi) {
    XrVulkanGraphicsDeviceGetInfoKHR info{XR_TYPE_VULKAN_GRAPHICS_DEVICE_GET_INFO_KHR};
    info.systemId = system;
    info.vulkanInstance = vi;
    VkPhysicalDevice out = VK_NULL_HANDLE;
    check(function<PFN_xrGetVulkanGraphicsDevice2KHR>(instance, "xrGetVulkanGraphicsDevice2KHR")(instance, &info, &out),
          "xrGetVulkanGraphicsDevice2KHR");
    return out;
  };
  co.createDevice = [instance, system](VkPhysicalDevice physical, const VkDeviceCreateInfo& dci) {
    XrVulkanDeviceCreateInfoKHR info{XR_TYPE_VULKAN_DEVICE_CREATE_INFO_KHR};
    info.systemId = system;
    info.pfnGetInstanceProcAddr = &vkGetInstanceProcAddr;
    info.vulkanPhysicalDevice = physical;
    info.vulkanCreateInfo = &dci;
    VkDevice out = VK_NULL_HANDLE;
    VkResult vr = VK_ERROR_UNKNOWN;
    check(function<PFN_xrCreateVulkanDeviceKHR>(instance, "xrCreateVulkanDeviceKHR")(instance, &info, &out, &vr),
          "xrCreateVulkanDeviceKHR");
    return vr == VK_SUCCESS ? out : VK_NULL_HANDLE;
  };
  return co;
}

double Instance::toSteady(XrTime time) const {
  timespec ts{};
  check(toTimespec_(instance_, time, &ts), "xrConvertTimeToTimespecTimeKHR");
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

XrTime Instance::fromSteady(double seconds) const {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(std::floor(seconds));
  ts.tv_nsec = static_cast<long>((seconds - std::floor(seconds)) * 1e9);
  XrTime t = 0;
  check(fromTimespec_(instance_, &ts, &t), "xrConvertTimespecTimeToTimeKHR");
  return t;
}

}  // namespace mhg::xr
