#pragma once
// Puts a SplatTarget over a background colour into a colour image someone else owns: a
// window's swapchain image (Presenter) or an OpenXR swapchain image (the VR client). The pass
// is begun by begin() and ended by end(), so a client may draw its UI in between.
// Splat colours are display-referred, as the reference writes them. Into an _SRGB image the
// shader decodes them first, so the bytes stored are the same as in a UNORM image, and an
// OpenXR compositor, which reads an _SRGB image as encoded, shows them as meant.
#include <vulkan/vulkan.h>

#include <array>

#include "mhg/math/types.h"
#include "mhg/render/context.h"
#include "mhg/render/splat_renderer.h"
#include "mhg/render/vk_handle.h"

namespace mhg::render {

class Compositor {
 public:
  // Sources one frame may composite, e.g. a window's view or each eye of a headset.
  static constexpr uint32_t kSlots = 4;

  // Images of `format`, left in `finalLayout` after the pass (PRESENT_SRC for a window,
  // COLOR_ATTACHMENT_OPTIMAL for OpenXR). Their content before the pass is discarded.
  Compositor(VulkanContext& context, VkFormat format, VkImageLayout finalLayout);
  ~Compositor();
  Compositor(const Compositor&) = delete;
  Compositor& operator=(const Compositor&) = delete;

  // A framebuffer of this compositor's pass on `view` (an image of the format given).
  vk::Framebuffer framebuffer(VkImageView view, VkExtent2D extent) const;
  // Begins the pass on `framebuffer` and draws `image` (sized `extent`) over `background`.
  // `slot` (< kSlots) tells apart the sources of one frame; the previous frame that used the
  // same slot must have finished.
  void begin(VkCommandBuffer cmd, VkFramebuffer framebuffer, VkExtent2D extent, const SplatTarget& image,
             const Vec3f& background, uint32_t slot = 0);
  void end(VkCommandBuffer cmd);

  VkRenderPass renderPass() const { return renderPass_; }
  VkFormat format() const { return format_; }
  static bool isSrgb(VkFormat format);

 private:
  VulkanContext& context_;
  VkFormat format_;
  // Released in reverse order once the device is idle; the render pass last.
  vk::RenderPass renderPass_;
  vk::DescriptorSetLayout setLayout_;
  vk::PipelineLayout layout_;
  vk::Pipeline pipeline_;
  vk::DescriptorPool pool_;
  vk::Sampler sampler_;
  std::array<VkDescriptorSet, kSlots> sets_{};  // freed with the pool
  std::array<VkImageView, kSlots> bound_{};     // the target each slot's set samples
};

}  // namespace mhg::render
