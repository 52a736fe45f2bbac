#pragma once
// A buffer with its own memory, and the helpers the renderer's passes share.
#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <utility>

#include "mhg/render/context.h"
#include "mhg/render/vk_handle.h"

namespace mhg::render::detail {

class Buffer {
 public:
  Buffer() = default;
  // Host-visible buffers are persistently mapped (coherent memory).
  Buffer(const VulkanContext& context, VkDeviceSize size, VkBufferUsageFlags usage, bool hostVisible);
  Buffer(Buffer&& o) noexcept { *this = std::move(o); }
  Buffer& operator=(Buffer&& o) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer handle() const { return buffer_.get(); }
  VkDeviceSize size() const { return size_; }
  void* mapped() const { return mapped_; }
  void reset();

 private:
  vk::Memory memory_;  // declared first: released after the buffer bound to it
  vk::Buffer buffer_;
  VkDeviceSize size_ = 0;
  void* mapped_ = nullptr;
};

// Copies `bytes` into a device-local buffer through a staging buffer (waits for the copy).
void upload(const VulkanContext& context, const Buffer& dst, const void* bytes, VkDeviceSize size);

// A view of all of `buffer` as texels of `format`, for texelFetch.
vk::BufferView createTexelView(VkDevice device, VkBuffer buffer, VkFormat format);

vk::ShaderModule createShader(VkDevice device, const uint32_t* code, size_t bytes);

// A global memory barrier; the passes here are few and large, so per-buffer barriers would
// gain nothing.
void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                   VkPipelineStageFlags dstStage, VkAccessFlags dstAccess);

// A layout transition of a colour image's only level and layer, with its dependency.
void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                  VkPipelineStageFlags srcStage, VkAccessFlags srcAccess, VkPipelineStageFlags dstStage,
                  VkAccessFlags dstAccess);

// The previous frame (or view) must be done reading what a stage overwrites; each stage can be
// recorded alone, so each says so (an execution dependency, cheap when repeated).
void afterPreviousReads(VkCommandBuffer cmd);

// Workgroups of `size` covering n items.
inline uint32_t groups(size_t n, uint32_t size) { return static_cast<uint32_t>((n + size - 1) / size); }

}  // namespace mhg::render::detail
