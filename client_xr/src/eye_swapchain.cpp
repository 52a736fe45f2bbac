#include "eye_swapchain.h"

#include <algorithm>

namespace mhg::xr {

int64_t chooseSwapchainFormat(XrSession session) {
  uint32_t n = 0;
  check(xrEnumerateSwapchainFormats(session, 0, &n, nullptr), "xrEnumerateSwapchainFormats");
  std::vector<int64_t> formats(n);
  check(xrEnumerateSwapchainFormats(session, n, &n, formats.data()), "xrEnumerateSwapchainFormats");
  for (int64_t want :
       {VK_FORMAT_R8G8B8A8_SRGB, VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_B8G8R8A8_UNORM})
    if (std::find(formats.begin(), formats.end(), want) != formats.end()) return want;
  throw XrFailure(XR_ERROR_SWAPCHAIN_FORMAT_UNSUPPORTED,
                  "the runtime offers no 8-bit RGBA or BGRA swapchain format (" + std::to_string(n) + " formats)");
}

VkFormat unormViewFormat(int64_t format) {
  switch (format) {
    case VK_FORMAT_R8G8B8A8_SRGB:
      return VK_FORMAT_R8G8B8A8_UNORM;
    case VK_FORMAT_B8G8R8A8_SRGB:
      return VK_FORMAT_B8G8R8A8_UNORM;
    default:
      return static_cast<VkFormat>(format);
  }
}

EyeSwapchain::EyeSwapchain(XrSession session, render::VulkanContext& context, const render::Compositor& compositor,
                           int64_t format, uint32_t width, uint32_t height)
    : width_(width), height_(height) {
  XrSwapchainCreateInfo info{XR_TYPE_SWAPCHAIN_CREATE_INFO};
  const VkFormat viewFormat = compositor.format();
  info.usageFlags = XR_SWAPCHAIN_USAGE_COLOR_ATTACHMENT_BIT |
                    (viewFormat != format ? XR_SWAPCHAIN_USAGE_MUTABLE_FORMAT_BIT : XrSwapchainUsageFlags{0});
  info.format = format;
  info.sampleCount = 1;
  info.width = width;
  info.height = height;
  info.faceCount = info.arraySize = info.mipCount = 1;
  check(xrCreateSwapchain(session, &info, &swapchain_), "xrCreateSwapchain");
  try {
    uint32_t count = 0;
    check(xrEnumerateSwapchainImages(swapchain_, 0, &count, nullptr), "xrEnumerateSwapchainImages");
    std::vector<XrSwapchainImageVulkan2KHR> images(count, {XR_TYPE_SWAPCHAIN_IMAGE_VULKAN2_KHR});
    check(xrEnumerateSwapchainImages(swapchain_, count, &count,
                                     reinterpret_cast<XrSwapchainImageBaseHeader*>(images.data())),
          "xrEnumerateSwapchainImages");
    for (const XrSwapchainImageVulkan2KHR& image : images) {
      VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
      vci.image = image.image;
      vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
      vci.format = viewFormat;
      vci.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
      render::vk::ImageView& view = views_.emplace_back();
      if (vkCreateImageView(context.device(), &vci, nullptr, view.replace(context.device())) != VK_SUCCESS)
        throw render::VulkanError("cannot create a view of a swapchain image");
      framebuffers_.push_back(compositor.framebuffer(view, extent()));
    }
  } catch (...) {
    framebuffers_.clear();
    views_.clear();
    xrDestroySwapchain(swapchain_);
    throw;
  }
}

EyeSwapchain::~EyeSwapchain() {
  framebuffers_.clear();
  views_.clear();
  xrDestroySwapchain(swapchain_);
}

VkFramebuffer EyeSwapchain::acquire() {
  uint32_t index = 0;
  check(xrAcquireSwapchainImage(swapchain_, nullptr, &index), "xrAcquireSwapchainImage");
  XrSwapchainImageWaitInfo wi{XR_TYPE_SWAPCHAIN_IMAGE_WAIT_INFO};
  wi.timeout = XR_INFINITE_DURATION;
  check(xrWaitSwapchainImage(swapchain_, &wi), "xrWaitSwapchainImage");
  return framebuffers_.at(index);
}

void EyeSwapchain::release() {
  XrSwapchainImageReleaseInfo ri{XR_TYPE_SWAPCHAIN_IMAGE_RELEASE_INFO};
  check(xrReleaseSwapchainImage(swapchain_, &ri), "xrReleaseSwapchainImage");
}

}  // namespace mhg::xr
