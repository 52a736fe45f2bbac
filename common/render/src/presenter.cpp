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
  // The window pass: cleared, composited, then the client's UI; ends ready to present.
  VkSubpassDependency dep{};
  dep.srcSubpass = VK_SUBPASS_EXTERNAL;
  dep.dstSubpass = 0;
  dep.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dep.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dep.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  renderPass_ = detail::createColorPass(device, format_, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, {dep});

  VkDescriptorSetLayoutBinding binding{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT,
                                       nullptr};
  VkDescriptorSetLayoutCreateInfo sli{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  sli.bindingCount = 1;
  sli.pBindings = &binding;
  MHG_VK(vkCreateDescriptorSetLayout(device, &sli, nullptr, setLayout_.replace(device)));
  layout_ = detail::createPipelineLayout(device, setLayout_, {VK_SHADER_STAGE_FRAGMENT_BIT, 0, 16});
  {
    const vk::ShaderModule vert =
        detail::createShader(device, shaders::fullscreenVert.words, shaders::fullscreenVert.bytes);
    const vk::ShaderModule frag =
        detail::createShader(device, shaders::compositeFrag.words, shaders::compositeFrag.bytes);
    VkPipelineColorBlendAttachmentState opaque{};
    opaque.colorWriteMask = 0xf;
    pipeline_ = detail::createGraphicsPipeline(device, layout_, renderPass_, vert, frag, opaque);
  }

  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1};
  VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dpi.maxSets = 1;
  dpi.poolSizeCount = 1;
  dpi.pPoolSizes = &size;
  MHG_VK(vkCreateDescriptorPool(device, &dpi, nullptr, pool_.replace(device)));
  VkDescriptorSetAllocateInfo dai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  dai.descriptorPool = pool_;
  dai.descriptorSetCount = 1;
  dai.pSetLayouts = setLayout_.ptr();
  MHG_VK(vkAllocateDescriptorSets(device, &dai, &set_));
  VkSamplerCreateInfo sci{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  sci.magFilter = sci.minFilter = VK_FILTER_NEAREST;
  sci.addressModeU = sci.addressModeV = sci.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  MHG_VK(vkCreateSampler(device, &sci, nullptr, sampler_.replace(device)));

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
    VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fci.renderPass = renderPass_;
    fci.attachmentCount = 1;
    fci.pAttachments = view.ptr();
    fci.width = extent_.width;
    fci.height = extent_.height;
    fci.layers = 1;
    MHG_VK(vkCreateFramebuffer(device, &fci, nullptr, framebuffers_.emplace_back().replace(device)));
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
  if (image.width() != static_cast<int>(extent_.width) || image.height() != static_cast<int>(extent_.height))
    throw VulkanError("the splat image must have the window's size");
  if (image.view() != boundView_) {
    // Safe to rewrite: beginFrame waited for the only frame that could be using the set.
    VkDescriptorImageInfo info{sampler_, image.view(), SplatTarget::kLayout};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = set_;
    w.dstBinding = 0;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    w.pImageInfo = &info;
    vkUpdateDescriptorSets(context_.device(), 1, &w, 0, nullptr);
    boundView_ = image.view();
  }
  VkClearValue clear{};
  VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  rbi.renderPass = renderPass_;
  rbi.framebuffer = framebuffers_[imageIndex_];
  rbi.renderArea = {{0, 0}, extent_};
  rbi.clearValueCount = 1;
  rbi.pClearValues = &clear;
  vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
  const VkViewport viewport{0, 0, static_cast<float>(extent_.width), static_cast<float>(extent_.height), 0, 1};
  vkCmdSetViewport(cmd, 0, 1, &viewport);
  vkCmdSetScissor(cmd, 0, 1, &rbi.renderArea);
  const float push[4] = {background.x(), background.y(), background.z(), 1.0f};
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_, 0, nullptr);
  vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof push, push);
  vkCmdDraw(cmd, 3, 1, 0, 0);
}

void Presenter::endFrame(VkCommandBuffer cmd, Image* capture) {
  vkCmdEndRenderPass(cmd);
  const VkImage image = images_[imageIndex_];
  detail::Buffer readback;
  const bool capturing = capture && canCapture_;
  if (capture && !canCapture_) throw VulkanError("this window's swapchain cannot be read back for a screenshot");
  if (capturing) {
    readback = detail::Buffer(context_, 4ull * extent_.width * extent_.height, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
    auto transition = [&](VkImageLayout from, VkImageLayout to, VkAccessFlags src, VkAccessFlags dst) {
      VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
      b.srcAccessMask = src;
      b.dstAccessMask = dst;
      b.oldLayout = from;
      b.newLayout = to;
      b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
      b.image = image;
      b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
      vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                           VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr, 1, &b);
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
