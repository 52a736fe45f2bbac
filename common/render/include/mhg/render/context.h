#pragma once
// The Vulkan instance, device and queue the splat renderer and the clients share. Picks a
// device by type (discrete, integrated, virtual, then CPU such as Mesa lavapipe) unless
// MHG_VK_DEVICE names part of a device's name; turns on the Khronos validation layer when
// asked (option or MHG_VK_VALIDATION=1) and where it is installed, counting what it reports.
#include <vulkan/vulkan.h>

#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mhg/render/vk_handle.h"

namespace mhg::render {

// A failed Vulkan call or a device that cannot do what is asked; the message says which.
struct VulkanError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ContextOptions {
  bool validation = false;                      // also on with MHG_VK_VALIDATION=1
  std::vector<std::string> instanceExtensions;  // e.g. what glfwGetRequiredInstanceExtensions lists
  // Creates the window surface once the instance exists; the device then must present to it.
  std::function<VkSurfaceKHR(VkInstance)> createSurface;
  std::vector<std::string> deviceExtensions;
  // For a runtime that makes the instance and device itself (OpenXR's XR_KHR_vulkan_enable2):
  // each hook is given what the context would pass to Vulkan and returns what was made (a
  // null handle is an error). Unset, the context calls Vulkan and ranks the devices itself.
  // Either way the context owns and destroys the instance and the device.
  std::function<VkInstance(const VkInstanceCreateInfo&)> createInstance;
  std::function<VkPhysicalDevice(VkInstance)> pickPhysicalDevice;
  std::function<VkDevice(VkPhysicalDevice, const VkDeviceCreateInfo&)> createDevice;
};

class VulkanContext {
 public:
  explicit VulkanContext(const ContextOptions& options = {});
  ~VulkanContext();
  VulkanContext(const VulkanContext&) = delete;
  VulkanContext& operator=(const VulkanContext&) = delete;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physicalDevice() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queueFamily() const { return family_; }
  VkSurfaceKHR surface() const { return surface_; }
  VkCommandPool commandPool() const { return pool_; }
  const VkPhysicalDeviceProperties& properties() const { return properties_; }
  std::string deviceName() const { return properties_.deviceName; }
  // Whether compute shaders may use subgroup arithmetic (subgroupAdd and the like).
  bool subgroupArithmetic() const { return subgroupArithmetic_; }
  bool validationEnabled() const { return static_cast<bool>(messenger_); }
  // Validation errors and warnings reported since the context was made (0 without validation).
  int validationMessages() const { return messages_.load(); }

  uint32_t memoryType(uint32_t typeBits, VkMemoryPropertyFlags required) const;
  // Records with `record`, submits, and waits for the queue to finish.
  void submitAndWait(const std::function<void(VkCommandBuffer)>& record) const;

 private:
  static VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                  VkDebugUtilsMessageTypeFlagsEXT types,
                                                  const VkDebugUtilsMessengerCallbackDataEXT* data, void* self);

  // Released in reverse order: the command pool, the device, then the instance's children
  // and the instance itself.
  vk::Instance instance_;
  vk::DebugMessenger messenger_;
  vk::Surface surface_;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties properties_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  bool subgroupArithmetic_ = false;
  vk::Device device_;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t family_ = 0;
  vk::CommandPool pool_;
  std::atomic<int> messages_{0};
};

}  // namespace mhg::render
