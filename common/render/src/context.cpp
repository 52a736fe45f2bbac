#include "mhg/render/context.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "vk_check.h"

namespace mhg::render {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool envFlag(const char* name) {
  const char* v = std::getenv(name);
  return v && *v && std::strcmp(v, "0") != 0;
}

bool hasLayer(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  return std::any_of(layers.begin(), layers.end(),
                     [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

bool hasInstanceExtension(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceExtensionProperties(nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> exts(n);
  vkEnumerateInstanceExtensionProperties(nullptr, &n, exts.data());
  return std::any_of(exts.begin(), exts.end(),
                     [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
}

int typeRank(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return 3;
    default:
      return 4;
  }
}

// A queue family with graphics and compute (and presentation to `surface` where given).
bool findFamily(VkPhysicalDevice device, VkSurfaceKHR surface, uint32_t* family) {
  uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(device, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(device, &n, families.data());
  for (uint32_t i = 0; i < n; ++i) {
    const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
    if ((families[i].queueFlags & need) != need) continue;
    if (surface) {
      VkBool32 present = VK_FALSE;
      vkGetPhysicalDeviceSurfaceSupportKHR(device, i, surface, &present);
      if (!present) continue;
    }
    *family = i;
    return true;
  }
  return false;
}

}  // namespace

VKAPI_ATTR VkBool32 VKAPI_CALL VulkanContext::onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                        VkDebugUtilsMessageTypeFlagsEXT,
                                                        const VkDebugUtilsMessengerCallbackDataEXT* data, void* self) {
  if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    static_cast<VulkanContext*>(self)->messages_++;
    spdlog::warn("vulkan validation: {}", data->pMessage);
  }
  return VK_FALSE;
}

VulkanContext::VulkanContext(const ContextOptions& options) {
  // Instance, with validation where asked for and installed.
  std::vector<const char*> extensions;
  for (const std::string& e : options.instanceExtensions) extensions.push_back(e.c_str());
  std::vector<const char*> layers;
  const bool wantValidation = options.validation || envFlag("MHG_VK_VALIDATION");
  const bool validation =
      wantValidation && hasLayer(kValidationLayer) && hasInstanceExtension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  if (wantValidation && !validation)
    spdlog::warn("vulkan: validation asked for but {} is not installed", kValidationLayer);
  if (validation) {
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "mhg";
  app.pEngineName = "mhg";
  app.apiVersion = VK_API_VERSION_1_1;
  VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ici.pApplicationInfo = &app;
  ici.enabledLayerCount = static_cast<uint32_t>(layers.size());
  ici.ppEnabledLayerNames = layers.data();
  ici.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  ici.ppEnabledExtensionNames = extensions.data();
  if (options.createInstance) {
    *instance_.replace() = options.createInstance(ici);
    if (!instance_) throw VulkanError("the instance hook made no Vulkan instance");
  } else {
    MHG_VK(vkCreateInstance(&ici, nullptr, instance_.replace()));
  }

  if (validation) {
    VkDebugUtilsMessengerCreateInfoEXT mci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    mci.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    mci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                      VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    mci.pfnUserCallback = &VulkanContext::onMessage;
    mci.pUserData = this;
    messenger_ = vk::DebugMessenger(instance_, mci);
  }
  if (options.createSurface) surface_ = vk::Surface(instance_, options.createSurface(instance_));

  // Device: the one the hook names, else the best-ranked one with a suitable queue, or the
  // one MHG_VK_DEVICE names.
  if (options.pickPhysicalDevice) {
    physical_ = options.pickPhysicalDevice(instance_);
    if (!physical_) throw VulkanError("the device hook named no Vulkan physical device");
    vkGetPhysicalDeviceProperties(physical_, &properties_);
    if (properties_.apiVersion < VK_API_VERSION_1_1 || !findFamily(physical_, surface_, &family_))
      throw VulkanError(std::string(properties_.deviceName) + " has no Vulkan 1.1 graphics+compute queue");
  }
  uint32_t n = 0;
  MHG_VK(vkEnumeratePhysicalDevices(instance_, &n, nullptr));
  std::vector<VkPhysicalDevice> devices(n);
  MHG_VK(vkEnumeratePhysicalDevices(instance_, &n, devices.data()));
  const char* hint = std::getenv("MHG_VK_DEVICE");
  int bestRank = 1 << 30;
  for (VkPhysicalDevice d : physical_ ? std::vector<VkPhysicalDevice>{} : devices) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(d, &p);
    uint32_t family = 0;
    if (p.apiVersion < VK_API_VERSION_1_1 || !findFamily(d, surface_, &family)) continue;
    int rank = typeRank(p.deviceType);
    if (hint && *hint) rank = std::strstr(p.deviceName, hint) ? 0 : rank + 10;
    if (rank < bestRank) {
      bestRank = rank;
      physical_ = d;
      family_ = family;
      properties_ = p;
    }
  }
  if (!physical_)
    throw VulkanError(devices.empty() ? "no Vulkan device found (install a driver, e.g. mesa-vulkan-drivers)"
                                      : "no Vulkan 1.1 device with a graphics+compute queue" +
                                            std::string(surface_ ? " that can present to the window" : ""));
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceProperties2 properties2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  properties2.pNext = &subgroup;
  vkGetPhysicalDeviceProperties2(physical_, &properties2);
  subgroupArithmetic_ = (subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) &&
                        (subgroup.supportedOperations & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT);

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qci.queueFamilyIndex = family_;
  qci.queueCount = 1;
  qci.pQueuePriorities = &priority;
  std::vector<const char*> deviceExtensions;
  for (const std::string& e : options.deviceExtensions) deviceExtensions.push_back(e.c_str());
  if (surface_) deviceExtensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  dci.queueCreateInfoCount = 1;
  dci.pQueueCreateInfos = &qci;
  dci.enabledExtensionCount = static_cast<uint32_t>(deviceExtensions.size());
  dci.ppEnabledExtensionNames = deviceExtensions.data();
  if (options.createDevice) {
    *device_.replace() = options.createDevice(physical_, dci);
    if (!device_) throw VulkanError("the device hook made no Vulkan device");
  } else {
    MHG_VK(vkCreateDevice(physical_, &dci, nullptr, device_.replace()));
  }
  vkGetDeviceQueue(device_, family_, 0, &queue_);

  VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pci.queueFamilyIndex = family_;
  MHG_VK(vkCreateCommandPool(device_, &pci, nullptr, pool_.replace(device_)));
  spdlog::info("vulkan: {} (Vulkan {}.{}){}", properties_.deviceName, VK_API_VERSION_MAJOR(properties_.apiVersion),
               VK_API_VERSION_MINOR(properties_.apiVersion), validation ? ", validation on" : "");
}

// The members release their objects once the device is done with them.
VulkanContext::~VulkanContext() {
  if (device_) vkDeviceWaitIdle(device_);
}

uint32_t VulkanContext::memoryType(uint32_t typeBits, VkMemoryPropertyFlags required) const {
  for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i)
    if ((typeBits & (1u << i)) && (memory_.memoryTypes[i].propertyFlags & required) == required) return i;
  throw VulkanError("no Vulkan memory type with the required properties");
}

void VulkanContext::submitAndWait(const std::function<void(VkCommandBuffer)>& record) const {
  const vk::CommandBuffer cmd(device_, pool_);
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  MHG_VK(vkBeginCommandBuffer(cmd, &bi));
  record(cmd);
  MHG_VK(vkEndCommandBuffer(cmd));
  vk::Fence fence;
  VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  MHG_VK(vkCreateFence(device_, &fci, nullptr, fence.replace(device_)));
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = cmd.ptr();
  MHG_VK(vkQueueSubmit(queue_, 1, &si, fence));
  MHG_VK(vkWaitForFences(device_, 1, fence.ptr(), VK_TRUE, UINT64_MAX));
}

}  // namespace mhg::render
