#pragma once
// Shows splat frames in a window: a swapchain on the context's surface (made by the client,
// e.g. with GLFW), a pass that puts a SplatTarget over the background, room in the same pass
// for the client's UI, and an optional capture of what was presented (screenshots).
// One frame in flight: beginFrame waits for the previous one, so buffers the renderer reads
// (node transforms) may be updated right after it.
#include <vulkan/vulkan.h>

#include <memory>
#include <vector>

#include "mhg/render/compositor.h"
#include "mhg/render/context.h"
#include "mhg/render/vk_handle.h"
#include "mhg/render/splat_renderer.h"

namespace mhg::render {

class Presenter {
 public:
  Presenter(VulkanContext& context, int width, int height, bool vsync = true);
  ~Presenter();
  Presenter(const Presenter&) = delete;
  Presenter& operator=(const Presenter&) = delete;

  // Recreates the swapchain for the window's new size in pixels.
  void resize(int width, int height);
  // Waits for the previous frame and acquires the next image; VK_NULL_HANDLE when there is
  // nothing to draw into (window minimised, or the swapchain needs resize()).
  VkCommandBuffer beginFrame();
  // Begins the window pass and draws `image` over `background`; the client's UI may follow.
  void composite(VkCommandBuffer cmd, const SplatTarget& image, const Vec3f& background);
  // Ends the pass, submits and presents. With `capture`, the presented image is also copied
  // back (waits for the frame) as RGB in [0, 1].
  void endFrame(VkCommandBuffer cmd, Image* capture = nullptr);

  VkRenderPass renderPass() const { return compositor_->renderPass(); }
  VkExtent2D extent() const { return extent_; }
  uint32_t imageCount() const { return static_cast<uint32_t>(images_.size()); }
  uint32_t minImageCount() const { return minImages_; }
  VkFormat format() const { return format_; }

 private:
  void createSwapchain(int width, int height);
  void destroySwapchain();

  VulkanContext& context_;
  bool vsync_;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkExtent2D extent_{0, 0};
  uint32_t minImages_ = 2;
  bool canCapture_ = false;
  // Released in reverse order once the device is idle: the swapchain's images first, the
  // compositor whose render pass they were made for last.
  std::unique_ptr<Compositor> compositor_;
  vk::CommandBuffer cmd_;
  vk::Semaphore acquired_;
  vk::Fence fence_;
  vk::Swapchain swapchain_;
  std::vector<VkImage> images_;  // the swapchain's own
  std::vector<vk::ImageView> views_;
  std::vector<vk::Framebuffer> framebuffers_;
  std::vector<vk::Semaphore> rendered_;  // per image
  uint32_t imageIndex_ = 0;
  bool stale_ = false;  // the swapchain is out of date until resize()
};

}  // namespace mhg::render
