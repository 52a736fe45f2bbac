#include "vulkan_images.h"

#include <cstring>

namespace mhg::xr {
namespace {

void check(VkResult r, const char* what) {
  if (r != VK_SUCCESS) throw VulkanError(std::string(what) + " failed (VkResult " + std::to_string(r) + ")");
}

bool isDepth(VkFormat f) {
  return f == VK_FORMAT_D16_UNORM || f == VK_FORMAT_D32_SFLOAT || f == VK_FORMAT_D24_UNORM_S8_UINT ||
         f == VK_FORMAT_D32_SFLOAT_S8_UINT;
}

bool isBgr(VkFormat f) { return f == VK_FORMAT_B8G8R8A8_SRGB || f == VK_FORMAT_B8G8R8A8_UNORM; }

}  // namespace

bool isReadableColor(VkFormat f) { return f == VK_FORMAT_R8G8B8A8_SRGB || f == VK_FORMAT_R8G8B8A8_UNORM || isBgr(f); }

VulkanDevice::VulkanDevice(PFN_vkGetInstanceProcAddr gipa, VkInstance instance, VkPhysicalDevice physical,
                           VkDevice device, uint32_t queueFamily, uint32_t queueIndex)
    : physical_(physical), device_(device) {
  auto instanceFn = [&](const char* name) {
    auto f = gipa(instance, name);
    if (!f) throw VulkanError(std::string("the application's Vulkan has no ") + name);
    return f;
  };
  vkGetPhysicalDeviceMemoryProperties =
      reinterpret_cast<PFN_vkGetPhysicalDeviceMemoryProperties>(instanceFn("vkGetPhysicalDeviceMemoryProperties"));
  vkGetPhysicalDeviceFormatProperties =
      reinterpret_cast<PFN_vkGetPhysicalDeviceFormatProperties>(instanceFn("vkGetPhysicalDeviceFormatProperties"));
  vkGetDeviceProcAddr = reinterpret_cast<PFN_vkGetDeviceProcAddr>(instanceFn("vkGetDeviceProcAddr"));
  auto deviceFn = [&](const char* name) {
    auto f = vkGetDeviceProcAddr(device, name);
    if (!f) throw VulkanError(std::string("the application's Vulkan device has no ") + name);
    return f;
  };
#define MHG_XR_LOAD(name) name = reinterpret_cast<PFN_##name>(deviceFn(#name));
  MHG_XR_LOAD(vkGetDeviceQueue)
  MHG_XR_LOAD(vkCreateImage)
  MHG_XR_LOAD(vkDestroyImage)
  MHG_XR_LOAD(vkGetImageMemoryRequirements)
  MHG_XR_LOAD(vkAllocateMemory)
  MHG_XR_LOAD(vkFreeMemory)
  MHG_XR_LOAD(vkBindImageMemory)
  MHG_XR_LOAD(vkCreateBuffer)
  MHG_XR_LOAD(vkDestroyBuffer)
  MHG_XR_LOAD(vkGetBufferMemoryRequirements)
  MHG_XR_LOAD(vkBindBufferMemory)
  MHG_XR_LOAD(vkMapMemory)
  MHG_XR_LOAD(vkUnmapMemory)
  MHG_XR_LOAD(vkCreateCommandPool)
  MHG_XR_LOAD(vkDestroyCommandPool)
  MHG_XR_LOAD(vkResetCommandPool)
  MHG_XR_LOAD(vkAllocateCommandBuffers)
  MHG_XR_LOAD(vkBeginCommandBuffer)
  MHG_XR_LOAD(vkEndCommandBuffer)
  MHG_XR_LOAD(vkCmdPipelineBarrier)
  MHG_XR_LOAD(vkCmdCopyImageToBuffer)
  MHG_XR_LOAD(vkQueueSubmit)
  MHG_XR_LOAD(vkCreateFence)
  MHG_XR_LOAD(vkDestroyFence)
  MHG_XR_LOAD(vkResetFences)
  MHG_XR_LOAD(vkWaitForFences)
#undef MHG_XR_LOAD
  vkGetDeviceQueue(device, queueFamily, queueIndex, &queue_);
  if (!queue_) throw VulkanError("the graphics binding's queue does not exist");
  VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool.queueFamilyIndex = queueFamily;
  check(vkCreateCommandPool(device, &pool, nullptr, &pool_), "vkCreateCommandPool");
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = pool_;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkResult r = vkAllocateCommandBuffers(device, &alloc, &cmd_);
  if (r == VK_SUCCESS) r = vkCreateFence(device, &fence, nullptr, &fence_);
  if (r != VK_SUCCESS) {
    vkDestroyCommandPool(device, pool_, nullptr);
    check(r, "allocating the runtime's command buffer");
  }
}

VulkanDevice::~VulkanDevice() {
  vkDestroyFence(device_, fence_, nullptr);
  vkDestroyCommandPool(device_, pool_, nullptr);
}

void VulkanDevice::begin() {
  check(vkResetCommandPool(device_, pool_, 0), "vkResetCommandPool");
  VkCommandBufferBeginInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  check(vkBeginCommandBuffer(cmd_, &info), "vkBeginCommandBuffer");
}

void VulkanDevice::endSubmitWait() {
  check(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd_;
  check(vkResetFences(device_, 1, &fence_), "vkResetFences");
  check(vkQueueSubmit(queue_, 1, &submit, fence_), "vkQueueSubmit");
  check(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
}

uint32_t VulkanDevice::memoryType(uint32_t typeBits, VkMemoryPropertyFlags want) const {
  VkPhysicalDeviceMemoryProperties props;
  vkGetPhysicalDeviceMemoryProperties(physical_, &props);
  for (uint32_t i = 0; i < props.memoryTypeCount; ++i)
    if ((typeBits & (1u << i)) && (props.memoryTypes[i].propertyFlags & want) == want) return i;
  throw VulkanError("no Vulkan memory type fits the runtime's images");
}

bool VulkanDevice::formatSupports(VkFormat format, VkFormatFeatureFlags features) const {
  VkFormatProperties props;
  vkGetPhysicalDeviceFormatProperties(physical_, format, &props);
  return (props.optimalTilingFeatures & features) == features;
}

SwapchainImages::SwapchainImages(VulkanDevice& vk, VkFormat format, VkImageCreateFlags flags, VkImageUsageFlags usage,
                                 uint32_t width, uint32_t height, uint32_t layers, uint32_t mips, uint32_t count)
    : vk_(vk), format_(format), color_(!isDepth(format)) {
  layout_ = color_ ? VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL : VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  try {
    for (uint32_t i = 0; i < count; ++i) {
      VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
      info.flags = flags;
      info.imageType = VK_IMAGE_TYPE_2D;
      info.format = format;
      info.extent = {width, height, 1};
      info.mipLevels = mips;
      info.arrayLayers = layers;
      info.samples = VK_SAMPLE_COUNT_1_BIT;
      info.tiling = VK_IMAGE_TILING_OPTIMAL;
      // Capture reads colour images back.
      info.usage = usage | (color_ ? VK_IMAGE_USAGE_TRANSFER_SRC_BIT : 0);
      info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
      VkImage image = VK_NULL_HANDLE;
      check(vk.vkCreateImage(vk.device(), &info, nullptr, &image), "vkCreateImage");
      images_.push_back(image);
      VkMemoryRequirements req;
      vk.vkGetImageMemoryRequirements(vk.device(), image, &req);
      VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
      alloc.allocationSize = req.size;
      alloc.memoryTypeIndex = vk.memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
      VkDeviceMemory memory = VK_NULL_HANDLE;
      check(vk.vkAllocateMemory(vk.device(), &alloc, nullptr, &memory), "vkAllocateMemory");
      memory_.push_back(memory);
      check(vk.vkBindImageMemory(vk.device(), image, memory, 0), "vkBindImageMemory");
    }
    // Applications render into an acquired image in its attachment layout from the start.
    vk.submitAndWait([&](VkCommandBuffer cmd) {
      for (VkImage image : images_) {
        VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
        b.srcAccessMask = 0;
        b.dstAccessMask = color_ ? VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT : VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
        b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        b.newLayout = layout_;
        b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        b.image = image;
        b.subresourceRange = {VkImageAspectFlags(color_ ? VK_IMAGE_ASPECT_COLOR_BIT : VK_IMAGE_ASPECT_DEPTH_BIT), 0,
                              mips, 0, layers};
        vk.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0,
                                nullptr, 0, nullptr, 1, &b);
      }
    });
  } catch (...) {
    release();
    throw;
  }
}

SwapchainImages::~SwapchainImages() { release(); }

void SwapchainImages::release() {
  for (VkImage image : images_) vk_.vkDestroyImage(vk_.device(), image, nullptr);
  for (VkDeviceMemory memory : memory_) vk_.vkFreeMemory(vk_.device(), memory, nullptr);
  images_.clear();
  memory_.clear();
}

std::vector<uint8_t> SwapchainImages::readRgb(uint32_t i, uint32_t layer, int32_t x, int32_t y, uint32_t w,
                                              uint32_t h) {
  if (!isReadableColor(format_)) throw VulkanError("capture reads only 8-bit RGBA/BGRA swapchains");
  const VkDeviceSize bytes = VkDeviceSize(w) * h * 4;
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = bytes;
  info.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  VkBuffer buffer = VK_NULL_HANDLE;
  check(vk_.vkCreateBuffer(vk_.device(), &info, nullptr, &buffer), "vkCreateBuffer");
  VkDeviceMemory memory = VK_NULL_HANDLE;
  std::vector<uint8_t> rgb;
  try {
    VkMemoryRequirements req;
    vk_.vkGetBufferMemoryRequirements(vk_.device(), buffer, &req);
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex =
        vk_.memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
    check(vk_.vkAllocateMemory(vk_.device(), &alloc, nullptr, &memory), "vkAllocateMemory");
    check(vk_.vkBindBufferMemory(vk_.device(), buffer, memory, 0), "vkBindBufferMemory");
    vk_.submitAndWait([&](VkCommandBuffer cmd) {
      VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
      b.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
      b.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
      b.oldLayout = layout_;
      b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
      b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
      b.image = images_[i];
      b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, layer, 1};
      vk_.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0,
                               nullptr, 0, nullptr, 1, &b);
      VkBufferImageCopy region{};
      region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, layer, 1};
      region.imageOffset = {x, y, 0};
      region.imageExtent = {w, h, 1};
      vk_.vkCmdCopyImageToBuffer(cmd, images_[i], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer, 1, &region);
      std::swap(b.oldLayout, b.newLayout);
      b.srcAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
      b.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_COLOR_ATTACHMENT_READ_BIT;
      vk_.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, 0, 0,
                               nullptr, 0, nullptr, 1, &b);
      VkBufferMemoryBarrier host{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};
      host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
      host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
      host.srcQueueFamilyIndex = host.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
      host.buffer = buffer;
      host.size = VK_WHOLE_SIZE;
      vk_.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0, nullptr, 1, &host,
                               0, nullptr);
    });
    void* mapped = nullptr;
    check(vk_.vkMapMemory(vk_.device(), memory, 0, bytes, 0, &mapped), "vkMapMemory");
    const auto* src = static_cast<const uint8_t*>(mapped);
    rgb.resize(size_t(w) * h * 3);
    const bool bgr = isBgr(format_);
    for (size_t p = 0; p < size_t(w) * h; ++p) {
      rgb[3 * p + 0] = src[4 * p + (bgr ? 2 : 0)];
      rgb[3 * p + 1] = src[4 * p + 1];
      rgb[3 * p + 2] = src[4 * p + (bgr ? 0 : 2)];
    }
    vk_.vkUnmapMemory(vk_.device(), memory);
  } catch (...) {
    vk_.vkDestroyBuffer(vk_.device(), buffer, nullptr);
    if (memory) vk_.vkFreeMemory(vk_.device(), memory, nullptr);
    throw;
  }
  vk_.vkDestroyBuffer(vk_.device(), buffer, nullptr);
  vk_.vkFreeMemory(vk_.device(), memory, nullptr);
  return rgb;
}

}  // namespace mhg::xr
