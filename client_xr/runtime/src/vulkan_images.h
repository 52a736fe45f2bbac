#pragma once
// The runtime's Vulkan work on the application's device: swapchain images (created there,
// moved to their attachment layout before the first acquire) and their readback for capture.
// Every function comes from the application's vkGetInstanceProcAddr, so the application's
// layers (validation among them) see the runtime's calls; the runtime links no libvulkan.
// The application's queue is used only inside runtime calls, and every submission is waited
// for before the call returns.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace mhg::xr {

struct VulkanError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class VulkanDevice {
 public:
  // Loads the functions and makes a command pool on the binding's queue family. Throws VulkanError.
  VulkanDevice(PFN_vkGetInstanceProcAddr gipa, VkInstance instance, VkPhysicalDevice physical, VkDevice device,
               uint32_t queueFamily, uint32_t queueIndex);
  ~VulkanDevice();
  VulkanDevice(const VulkanDevice&) = delete;
  VulkanDevice& operator=(const VulkanDevice&) = delete;

  // Records with `record`, submits on the application's queue and waits for it.
  template <class Record>
  void submitAndWait(Record record) {
    begin();
    record(cmd_);
    endSubmitWait();
  }
  uint32_t memoryType(uint32_t typeBits, VkMemoryPropertyFlags want) const;
  bool formatSupports(VkFormat format, VkFormatFeatureFlags features) const;

  VkDevice device() const { return device_; }

#define MHG_XR_VK_FN(name) PFN_##name name = nullptr;
  MHG_XR_VK_FN(vkGetPhysicalDeviceMemoryProperties)
  MHG_XR_VK_FN(vkGetPhysicalDeviceFormatProperties)
  MHG_XR_VK_FN(vkGetDeviceProcAddr)
  MHG_XR_VK_FN(vkGetDeviceQueue)
  MHG_XR_VK_FN(vkCreateImage)
  MHG_XR_VK_FN(vkDestroyImage)
  MHG_XR_VK_FN(vkGetImageMemoryRequirements)
  MHG_XR_VK_FN(vkAllocateMemory)
  MHG_XR_VK_FN(vkFreeMemory)
  MHG_XR_VK_FN(vkBindImageMemory)
  MHG_XR_VK_FN(vkCreateBuffer)
  MHG_XR_VK_FN(vkDestroyBuffer)
  MHG_XR_VK_FN(vkGetBufferMemoryRequirements)
  MHG_XR_VK_FN(vkBindBufferMemory)
  MHG_XR_VK_FN(vkMapMemory)
  MHG_XR_VK_FN(vkUnmapMemory)
  MHG_XR_VK_FN(vkCreateCommandPool)
  MHG_XR_VK_FN(vkDestroyCommandPool)
  MHG_XR_VK_FN(vkResetCommandPool)
  MHG_XR_VK_FN(vkAllocateCommandBuffers)
  MHG_XR_VK_FN(vkBeginCommandBuffer)
  MHG_XR_VK_FN(vkEndCommandBuffer)
  MHG_XR_VK_FN(vkCmdPipelineBarrier)
  MHG_XR_VK_FN(vkCmdCopyImageToBuffer)
  MHG_XR_VK_FN(vkQueueSubmit)
  MHG_XR_VK_FN(vkCreateFence)
  MHG_XR_VK_FN(vkDestroyFence)
  MHG_XR_VK_FN(vkResetFences)
  MHG_XR_VK_FN(vkWaitForFences)
#undef MHG_XR_VK_FN

 private:
  void begin();
  void endSubmitWait();

  VkPhysicalDevice physical_;
  VkDevice device_;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
};

// The images of one swapchain with their memory.
class SwapchainImages {
 public:
  // Throws VulkanError.
  SwapchainImages(VulkanDevice& vk, VkFormat format, VkImageCreateFlags flags, VkImageUsageFlags usage, uint32_t width,
                  uint32_t height, uint32_t layers, uint32_t mips, uint32_t count);
  ~SwapchainImages();
  SwapchainImages(const SwapchainImages&) = delete;
  SwapchainImages& operator=(const SwapchainImages&) = delete;

  uint32_t count() const { return static_cast<uint32_t>(images_.size()); }
  VkImage image(uint32_t i) const { return images_[i]; }
  bool isColor() const { return color_; }

  // A rectangle of one layer of image i, as 8-bit RGB rows (top first), the bytes as stored
  // (sRGB-encoded for an _SRGB format). Only 4-byte RGBA/BGRA colour formats.
  std::vector<uint8_t> readRgb(uint32_t i, uint32_t layer, int32_t x, int32_t y, uint32_t w, uint32_t h);

 private:
  void release();

  VulkanDevice& vk_;
  VkFormat format_;
  bool color_;
  VkImageLayout layout_;
  std::vector<VkImage> images_;
  std::vector<VkDeviceMemory> memory_;
};

// Whether the runtime offers `format`, and whether it is one capture can read.
bool isReadableColor(VkFormat format);

}  // namespace mhg::xr
