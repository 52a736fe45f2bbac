#include "mhg/render/presenter.h"

#include <algorithm>
#include <cstring>

#include "pipelines.h"
#include "resources.h"
#include "shaders.h"
#include "vk_check.h"

namespace mhg::render {
namespace {

VkSurfaceFormatKHR chooseFormat(VkPhysicalDevice physical, VkSurfaceKHR surface) {
  uint32_t n = 0;
  MHG_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface, &n, nullptr));
  std::vector<VkSurfaceFormatKHR> formats(n);
  MHG_VK(vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface, &n, formats.data()));
  if (formats.empty()) throw VulkanError("the window surface offers no formats");
  // Splat colours are display-referred, as the reference writes them: no sRGB encoding.
  for (VkFormat want : {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM})
    for (const VkSurfaceFormatKHR& f : formats)
      if (f.format == want) return f;
  return formats[0];
}

bool bgraFormat(VkFormat f) { return f == VK_FORMAT_B8G8R8A8_UNORM || f == VK_FORMAT_B8G8R8A8_SRGB; }

}  // namespace

Presenter::Presenter(VulkanContext& context, int width, int height, bool vsync) : context_(context), vsync_(vsync) {
  if (!context_.surface()) throw VulkanError("the Vulkan context was made without a window surface");
  const VkDevice device = context_.device();
  format_ = chooseFormat(context_.physicalDevice(), context_.surface()).format;
  // The window pass: composited, then the client's UI; ends ready to present.
  compositor_ = std::make_unique<Compositor>(context_, format_, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
  cmd_ = vk::CommandBuffer(device, context_.commandPool());
  VkSemaphoreCreateInfo semi{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  MHG_VK(vkCreateSemaphore(device, &semi, nullptr, acquired_.replace(device)));
  VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  fci.flags = VK_FENCE_CREATE_SIGNALED_BIT;
  MHG_VK(vkCreateFence(device, &fci, nullptr, fence_.replace(device)));
  createSwapchain(width, height);
}

// The members release their objects once the device is done with them.
Presenter::~Presenter() { vkDeviceWaitIdle(context_.device()); }

void Presenter::createSwapchain(int width, int height) {
  VkSurfaceCapabilitiesKHR caps;
  MHG_VK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(context_.physicalDevice(), context_.surface(), &caps));
  if (caps.currentExtent.width != UINT32_MAX) {
    extent_ = caps.currentExtent;
  } else {
    extent_.width = std::clamp<uint32_t>(width, caps.minImageExtent.width, caps.maxImageExtent.width);
    extent_.height = std::clamp<uint32_t>(height, caps.minImageExtent.height, caps.maxImageExtent.height);
  }
  if (extent_.width == 0 || extent_.height == 0) {
    stale_ = true;  // minimised: nothing to draw into until the next resize
    return;
  }
  minImages_ = std::max(2u, caps.minImageCount);
  uint32_t count = caps.minImageCount + 1;
  if (caps.maxImageCount) count = std::min(count, caps.maxImageCount);
  canCapture_ = (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) != 0;

  VkPresentModeKHR mode = VK_PRESENT_MODE_FIFO_KHR;  // always there; vsync
  if (!vsync_) {
    uint32_t n = 0;
    vkGetPhysicalDeviceSurfacePresentModesKHR(context_.physicalDevice(), context_.surface(), &n, nullptr);
    std::vector<VkPresentModeKHR> modes(n);
    vkGetPhysicalDeviceSurfacePresentModesKHR(context_.physicalDevice(), context_.surface(), &n, modes.data());
    for (VkPresentModeKHR m : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR})
      if (std::find(modes.begin(), modes.end(), m) != modes.end()) {
        mode = m;
        break;
      }
  }
  VkSwapchainCreateInfoKHR sci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  sci.surface = context_.surface();
  sci.minImageCount = count;
  sci.imageFormat = format_;
  sci.imageColorSpace = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
  sci.imageExtent = extent_;
  sci.imageArrayLayers = 1;
  sci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (canCapture_ ? VK_IMAGE_USAGE_TRANSFER_SRC_BIT : 0);
  sci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  sci.preTransform = caps.currentTransform;
  sci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  sci.presentMode = mode;
  sci.clipped = VK_TRUE;
  const VkDevice device = context_.device();
  MHG_VK(vkCreateSwapchainKHR(device, &sci, nullptr, swapchain_.replace(device)));
  uint32_t n = 0;
  MHG_VK(vkGetSwapchainImagesKHR(device, swapchain_, &n, nullptr));
  images_.resize(n);
  MHG_VK(vkGetSwapchainImagesKHR(device, swapchain_, &n, images_.data()));
  for (VkImage image : images_) {
    VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vci.image = image;
    vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vci.format = format_;
    vci.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vk::ImageView& view = views_.emplace_back();
    MHG_VK(vkCreateImageView(device, &vci, nullptr, view.replace(device)));
    framebuffers_.push_back(compositor_->framebuffer(view, extent_));
    VkSemaphoreCreateInfo semi{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    MHG_VK(vkCreateSemaphore(device, &semi, nullptr, rendered_.emplace_back().replace(device)));
  }
  stale_ = false;
}

void Presenter::destroySwapchain() {
  rendered_.clear();
  framebuffers_.clear();
  views_.clear();
  images_.clear();
  swapchain_.reset();
}

void Presenter::resize(int width, int height) {
  vkDeviceWaitIdle(context_.device());
  destroySwapchain();
  createSwapchain(width, height);
}

VkCommandBuffer Presenter::beginFrame() {
  if (stale_ || !swapchain_) return VK_NULL_HANDLE;
  const VkDevice device = context_.device();
  MHG_VK(vkWaitForFences(device, 1, fence_.ptr(), VK_TRUE, UINT64_MAX));
  const VkResult r = vkAcquireNextImageKHR(device, swapchain_, UINT64_MAX, acquired_, VK_NULL_HANDLE, &imageIndex_);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) {
    stale_ = true;
    return VK_NULL_HANDLE;
  }
  if (r != VK_SUBOPTIMAL_KHR) detail::check(r, "vkAcquireNextImageKHR");
  MHG_VK(vkResetFences(device, 1, fence_.ptr()));
  MHG_VK(vkResetCommandBuffer(cmd_, 0));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  MHG_VK(vkBeginCommandBuffer(cmd_, &bi));
  return cmd_;
}

void Presenter::composite(VkCommandBuffer cmd, const SplatTarget& image, const Vec3f& background) {
  // One frame in flight: beginFrame waited for the last one to use the compositor's slot.
  compositor_->begin(cmd, framebuffers_[imageIndex_], extent_, image, background);
}

void Presenter::endFrame(VkCommandBuffer cmd, Image* capture) {
  compositor_->end(cmd);
  const VkImage image = images_[imageIndex_];
  detail::Buffer readback;
  const bool capturing = capture && canCapture_;
  if (capture && !canCapture_) throw VulkanError("this window's swapchain cannot be read back for a screenshot");
  if (capturing) {
    readback = detail::Buffer(context_, 4ull * extent_.width * extent_.height, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
    auto transition = [&](VkImageLayout from, VkImageLayout to, VkAccessFlags src, VkAccessFlags dst) {
      detail::imageBarrier(cmd, image, from, to,
                           VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, src,
                           VK_PIPELINE_STAGE_TRANSFER_BIT, dst);
    };
    transition(VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
               VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {extent_.width, extent_.height, 1};
    vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.handle(), 1, &region);
    transition(VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_ACCESS_TRANSFER_READ_BIT, 0);
    detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                          VK_ACCESS_HOST_READ_BIT);
  }
  MHG_VK(vkEndCommandBuffer(cmd));
  const VkPipelineStageFlags wait = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.waitSemaphoreCount = 1;
  si.pWaitSemaphores = acquired_.ptr();
  si.pWaitDstStageMask = &wait;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  si.signalSemaphoreCount = 1;
  si.pSignalSemaphores = rendered_[imageIndex_].ptr();
  MHG_VK(vkQueueSubmit(context_.queue(), 1, &si, fence_));
  VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  pi.waitSemaphoreCount = 1;
  pi.pWaitSemaphores = rendered_[imageIndex_].ptr();
  pi.swapchainCount = 1;
  pi.pSwapchains = swapchain_.ptr();
  pi.pImageIndices = &imageIndex_;
  const VkResult r = vkQueuePresentKHR(context_.queue(), &pi);
  if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR)
    stale_ = true;
  else
    detail::check(r, "vkQueuePresentKHR");

  if (capturing) {
    MHG_VK(vkWaitForFences(context_.device(), 1, fence_.ptr(), VK_TRUE, UINT64_MAX));
    const size_t pixels = static_cast<size_t>(extent_.width) * extent_.height;
    capture->width = static_cast<int>(extent_.width);
    capture->height = static_cast<int>(extent_.height);
    capture->color.resize(3 * pixels);
    capture->alpha.assign(pixels, 1.0f);
    const auto* px = static_cast<const uint8_t*>(readback.mapped());
    const bool bgra = bgraFormat(format_);
    for (size_t p = 0; p < pixels; ++p)
      for (int c = 0; c < 3; ++c) capture->color[3 * p + c] = px[4 * p + (bgra ? 2 - c : c)] / 255.0f;
  }
}

}  // namespace mhg::render
