#pragma once
// Owners of Vulkan objects, as Vulkan-Samples and Magnum's Vk give every handle one: each
// object is destroyed exactly once, on every path (an exception halfway through building a
// pipeline included), and moving transfers the duty. A handle converts to the raw one for
// Vulkan calls; `replace(device)` hands vkCreate* the place to write a new one.
#include <vulkan/vulkan.h>

#include <utility>

namespace mhg::render::vk {

// One object made from `Parent` (a device, or an instance), destroyed by
// `Destroy(parent, handle, nullptr)`.
template <class Parent, class T, void (*Destroy)(Parent, T, const VkAllocationCallbacks*)>
class ChildHandle {
 public:
  ChildHandle() = default;
  ChildHandle(Parent parent, T handle) : parent_(parent), handle_(handle) {}
  ~ChildHandle() { reset(); }
  ChildHandle(ChildHandle&& o) noexcept : parent_(o.parent_), handle_(std::exchange(o.handle_, T(VK_NULL_HANDLE))) {}
  ChildHandle& operator=(ChildHandle&& o) noexcept {
    if (this != &o) {
      reset();
      parent_ = o.parent_;
      handle_ = std::exchange(o.handle_, T(VK_NULL_HANDLE));
    }
    return *this;
  }
  ChildHandle(const ChildHandle&) = delete;
  ChildHandle& operator=(const ChildHandle&) = delete;

  T get() const { return handle_; }
  operator T() const { return handle_; }  // NOLINT: passed straight to Vulkan calls
  const T* ptr() const { return &handle_; }
  explicit operator bool() const { return handle_ != T(VK_NULL_HANDLE); }

  // Destroys the object held (if any) and returns where vkCreate* writes the next one.
  T* replace(Parent parent) {
    reset();
    parent_ = parent;
    return &handle_;
  }
  void reset() {
    if (handle_ != T(VK_NULL_HANDLE)) Destroy(parent_, handle_, nullptr);
    handle_ = T(VK_NULL_HANDLE);
  }

 private:
  Parent parent_ = VK_NULL_HANDLE;
  T handle_ = T(VK_NULL_HANDLE);
};

template <class T, void (*Destroy)(VkDevice, T, const VkAllocationCallbacks*)>
using DeviceHandle = ChildHandle<VkDevice, T, Destroy>;

// An instance or a device: destroyed by `Destroy(handle, nullptr)`, after everything made
// from it (declare it before its children).
template <class T, void (*Destroy)(T, const VkAllocationCallbacks*)>
class RootHandle {
 public:
  RootHandle() = default;
  ~RootHandle() { reset(); }
  RootHandle(RootHandle&& o) noexcept : handle_(std::exchange(o.handle_, T(VK_NULL_HANDLE))) {}
  RootHandle& operator=(RootHandle&& o) noexcept {
    if (this != &o) {
      reset();
      handle_ = std::exchange(o.handle_, T(VK_NULL_HANDLE));
    }
    return *this;
  }
  RootHandle(const RootHandle&) = delete;
  RootHandle& operator=(const RootHandle&) = delete;

  T get() const { return handle_; }
  operator T() const { return handle_; }  // NOLINT: passed straight to Vulkan calls
  explicit operator bool() const { return handle_ != T(VK_NULL_HANDLE); }
  T* replace() {
    reset();
    return &handle_;
  }
  void reset() {
    if (handle_ != T(VK_NULL_HANDLE)) Destroy(handle_, nullptr);
    handle_ = T(VK_NULL_HANDLE);
  }

 private:
  T handle_ = T(VK_NULL_HANDLE);
};

using Instance = RootHandle<VkInstance, vkDestroyInstance>;
using Device = RootHandle<VkDevice, vkDestroyDevice>;
using Surface = ChildHandle<VkInstance, VkSurfaceKHR, vkDestroySurfaceKHR>;

using Buffer = DeviceHandle<VkBuffer, vkDestroyBuffer>;
using BufferView = DeviceHandle<VkBufferView, vkDestroyBufferView>;
using Memory = DeviceHandle<VkDeviceMemory, vkFreeMemory>;
using Image = DeviceHandle<VkImage, vkDestroyImage>;
using ImageView = DeviceHandle<VkImageView, vkDestroyImageView>;
using Sampler = DeviceHandle<VkSampler, vkDestroySampler>;
using Framebuffer = DeviceHandle<VkFramebuffer, vkDestroyFramebuffer>;
using RenderPass = DeviceHandle<VkRenderPass, vkDestroyRenderPass>;
using ShaderModule = DeviceHandle<VkShaderModule, vkDestroyShaderModule>;
using Pipeline = DeviceHandle<VkPipeline, vkDestroyPipeline>;
using PipelineLayout = DeviceHandle<VkPipelineLayout, vkDestroyPipelineLayout>;
using DescriptorSetLayout = DeviceHandle<VkDescriptorSetLayout, vkDestroyDescriptorSetLayout>;
using DescriptorPool = DeviceHandle<VkDescriptorPool, vkDestroyDescriptorPool>;
using Semaphore = DeviceHandle<VkSemaphore, vkDestroySemaphore>;
using Fence = DeviceHandle<VkFence, vkDestroyFence>;
using QueryPool = DeviceHandle<VkQueryPool, vkDestroyQueryPool>;
using Swapchain = DeviceHandle<VkSwapchainKHR, vkDestroySwapchainKHR>;
using CommandPool = DeviceHandle<VkCommandPool, vkDestroyCommandPool>;

// A debug-utils messenger (the extension's functions are looked up at run time).
class DebugMessenger {
 public:
  DebugMessenger() = default;
  // Creates one, or none when the instance lacks the extension.
  DebugMessenger(VkInstance instance, const VkDebugUtilsMessengerCreateInfoEXT& info);
  ~DebugMessenger() { reset(); }
  DebugMessenger(DebugMessenger&& o) noexcept { *this = std::move(o); }
  DebugMessenger& operator=(DebugMessenger&& o) noexcept {
    if (this != &o) {
      reset();
      instance_ = o.instance_;
      messenger_ = std::exchange(o.messenger_, VK_NULL_HANDLE);
    }
    return *this;
  }
  DebugMessenger(const DebugMessenger&) = delete;
  DebugMessenger& operator=(const DebugMessenger&) = delete;
  explicit operator bool() const { return messenger_ != VK_NULL_HANDLE; }
  void reset();

 private:
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
};

// A primary command buffer, given back to its pool.
class CommandBuffer {
 public:
  CommandBuffer() = default;
  CommandBuffer(VkDevice device, VkCommandPool pool);  // allocates one
  ~CommandBuffer() { reset(); }
  CommandBuffer(CommandBuffer&& o) noexcept { *this = std::move(o); }
  CommandBuffer& operator=(CommandBuffer&& o) noexcept {
    if (this != &o) {
      reset();
      device_ = o.device_;
      pool_ = o.pool_;
      cmd_ = std::exchange(o.cmd_, VK_NULL_HANDLE);
    }
    return *this;
  }
  CommandBuffer(const CommandBuffer&) = delete;
  CommandBuffer& operator=(const CommandBuffer&) = delete;

  VkCommandBuffer get() const { return cmd_; }
  operator VkCommandBuffer() const { return cmd_; }  // NOLINT: passed straight to Vulkan calls
  const VkCommandBuffer* ptr() const { return &cmd_; }
  void reset() {
    if (cmd_) vkFreeCommandBuffers(device_, pool_, 1, &cmd_);
    cmd_ = VK_NULL_HANDLE;
  }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
};

}  // namespace mhg::render::vk
