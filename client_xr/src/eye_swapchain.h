#pragma once
// One eye's OpenXR swapchain and, for each of its images, a view and a framebuffer of the
// compositor's pass. Destroyed before the session and the device.
#include <vector>

#include "mhg/render/compositor.h"
#include "openxr.h"

namespace mhg::xr {

// The colour format to ask for among those the runtime offers: 8-bit sRGB first (what
// runtimes composite best), then 8-bit UNORM. Throws XrFailure when none fits.
int64_t chooseSwapchainFormat(XrSession session);

// The format to write a swapchain of `format` through: an 8-bit sRGB format's UNORM twin, so
// the compositor stores its display-referred colours as they are instead of decoding them in
// the shader for the store to encode again (8-10% of the compositing on lavapipe); the
// format itself for any other.
VkFormat unormViewFormat(int64_t format);

class EyeSwapchain {
 public:
  // Images of `format` viewed in the compositor's format; where the two differ the swapchain
  // is asked for a mutable format (XrFailure if the runtime refuses).
  EyeSwapchain(XrSession session, render::VulkanContext& context, const render::Compositor& compositor, int64_t format,
               uint32_t width, uint32_t height);
  ~EyeSwapchain();
  EyeSwapchain(const EyeSwapchain&) = delete;
  EyeSwapchain& operator=(const EyeSwapchain&) = delete;

  // Acquires and waits for the next image; returns its framebuffer.
  VkFramebuffer acquire();
  void release();

  XrSwapchain handle() const { return swapchain_; }
  VkExtent2D extent() const { return {width_, height_}; }

 private:
  XrSwapchain swapchain_ = XR_NULL_HANDLE;
  uint32_t width_, height_;
  std::vector<render::vk::ImageView> views_;
  std::vector<render::vk::Framebuffer> framebuffers_;
};

}  // namespace mhg::xr
