// XR_KHR_vulkan_enable2: the runtime makes the application's VkInstance and VkDevice with the
// application's own vkGetInstanceProcAddr (and the layers behind it), and names the physical
// device. vkCreateDevice must be fetched with the VkInstance it belongs to: fetched with
// NULL it comes back null.
#include "api.h"

namespace mhg::xr {
namespace {

// Discrete before integrated before virtual before CPU (lavapipe last, used where alone).
int preference(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
  }
}

}  // namespace

XrResult api::GetVulkanGraphicsRequirements2KHR(XrInstance handle, XrSystemId system,
                                                XrGraphicsRequirementsVulkan2KHR* req) {
  auto lock = lockApi();
  Instance* in = findInstance(handle);
  if (!in) return XR_ERROR_HANDLE_INVALID;
  if (system != kSystemId) return XR_ERROR_SYSTEM_INVALID;
  if (!typed(req, XR_TYPE_GRAPHICS_REQUIREMENTS_VULKAN2_KHR)) return XR_ERROR_VALIDATION_FAILURE;
  req->minApiVersionSupported = XR_MAKE_VERSION(1, 0, 0);
  req->maxApiVersionSupported = XR_MAKE_VERSION(1, 3, 0);
  in->graphicsRequirementsQueried = true;
  return XR_SUCCESS;
}

XrResult api::CreateVulkanInstanceKHR(XrInstance handle, const XrVulkanInstanceCreateInfoKHR* info,
                                      VkInstance* vkInstance, VkResult* vkResult) {
  auto lock = lockApi();
  Instance* in = findInstance(handle);
  if (!in) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_VULKAN_INSTANCE_CREATE_INFO_KHR) || !vkInstance || !vkResult || !info->pfnGetInstanceProcAddr ||
      !info->vulkanCreateInfo || info->createFlags != 0)
    return XR_ERROR_VALIDATION_FAILURE;
  if (info->systemId != kSystemId) return XR_ERROR_SYSTEM_INVALID;
  auto create = reinterpret_cast<PFN_vkCreateInstance>(info->pfnGetInstanceProcAddr(VK_NULL_HANDLE, "vkCreateInstance"));
  if (!create) return XR_ERROR_RUNTIME_FAILURE;
  *vkResult = create(info->vulkanCreateInfo, info->vulkanAllocator, vkInstance);
  if (*vkResult == VK_SUCCESS) in->vkInstances[*vkInstance] = info->pfnGetInstanceProcAddr;
  return XR_SUCCESS;
}

XrResult api::GetVulkanGraphicsDevice2KHR(XrInstance handle, const XrVulkanGraphicsDeviceGetInfoKHR* info,
                                          VkPhysicalDevice* out) {
  auto lock = lockApi();
  Instance* in = findInstance(handle);
  if (!in) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_VULKAN_GRAPHICS_DEVICE_GET_INFO_KHR) || !out) return XR_ERROR_VALIDATION_FAILURE;
  if (info->systemId != kSystemId) return XR_ERROR_SYSTEM_INVALID;
  const auto known = in->vkInstances.find(info->vulkanInstance);
  if (known == in->vkInstances.end()) {
    logError("xrGetVulkanGraphicsDevice2KHR: the VkInstance was not made by xrCreateVulkanInstanceKHR");
    return XR_ERROR_VALIDATION_FAILURE;
  }
  const VkInstance vi = info->vulkanInstance;
  auto enumerate = reinterpret_cast<PFN_vkEnumeratePhysicalDevices>(known->second(vi, "vkEnumeratePhysicalDevices"));
  auto properties = reinterpret_cast<PFN_vkGetPhysicalDeviceProperties>(known->second(vi, "vkGetPhysicalDeviceProperties"));
  if (!enumerate || !properties) return XR_ERROR_RUNTIME_FAILURE;
  uint32_t n = 0;
  enumerate(vi, &n, nullptr);
  std::vector<VkPhysicalDevice> devices(n);
  if (n == 0 || enumerate(vi, &n, devices.data()) < 0) {
    logError("xrGetVulkanGraphicsDevice2KHR: Vulkan lists no physical device");
    return XR_ERROR_RUNTIME_FAILURE;
  }
  VkPhysicalDevice best = devices[0];
  int bestRank = 99;
  for (VkPhysicalDevice d : devices) {
    VkPhysicalDeviceProperties p;
    properties(d, &p);
    if (preference(p.deviceType) < bestRank) best = d, bestRank = preference(p.deviceType);
  }
  in->vkPhysicalDevices[best] = vi;
  *out = best;
  return XR_SUCCESS;
}

XrResult api::CreateVulkanDeviceKHR(XrInstance handle, const XrVulkanDeviceCreateInfoKHR* info, VkDevice* vkDevice,
                                    VkResult* vkResult) {
  auto lock = lockApi();
  Instance* in = findInstance(handle);
  if (!in) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_VULKAN_DEVICE_CREATE_INFO_KHR) || !vkDevice || !vkResult || !info->pfnGetInstanceProcAddr ||
      !info->vulkanCreateInfo || info->createFlags != 0)
    return XR_ERROR_VALIDATION_FAILURE;
  if (info->systemId != kSystemId) return XR_ERROR_SYSTEM_INVALID;
  const auto physical = in->vkPhysicalDevices.find(info->vulkanPhysicalDevice);
  if (physical == in->vkPhysicalDevices.end()) {
    logError("xrCreateVulkanDeviceKHR: the physical device is not the one xrGetVulkanGraphicsDevice2KHR named");
    return XR_ERROR_VALIDATION_FAILURE;
  }
  auto create = reinterpret_cast<PFN_vkCreateDevice>(info->pfnGetInstanceProcAddr(physical->second, "vkCreateDevice"));
  if (!create) return XR_ERROR_RUNTIME_FAILURE;
  *vkResult = create(info->vulkanPhysicalDevice, info->vulkanCreateInfo, info->vulkanAllocator, vkDevice);
  return XR_SUCCESS;
}

}  // namespace mhg::xr
