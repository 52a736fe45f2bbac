#include "mhg/render/compositor.h"

#include "pipelines.h"
#include "resources.h"
#include "shaders.h"
#include "vk_check.h"

namespace mhg::render {

bool Compositor::isSrgb(VkFormat f) {
  return f == VK_FORMAT_B8G8R8A8_SRGB || f == VK_FORMAT_R8G8B8A8_SRGB || f == VK_FORMAT_A8B8G8R8_SRGB_PACK32;
}

Compositor::Compositor(VulkanContext& context, VkFormat format, VkImageLayout finalLayout)
    : context_(context), format_(format) {
  const VkDevice device = context_.device();
  // In: the image's previous use as an attachment (the last frame, or a runtime's own
  // transition), and the splat pass's writes, made visible to sampling by that pass.
  VkSubpassDependency dep{};
  dep.srcSubpass = VK_SUBPASS_EXTERNAL;
  dep.dstSubpass = 0;
  dep.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dep.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dep.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  renderPass_ = detail::createColorPass(device, format_, finalLayout, {dep});

  VkDescriptorSetLayoutBinding binding{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT,
                                       nullptr};
  VkDescriptorSetLayoutCreateInfo sli{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  sli.bindingCount = 1;
  sli.pBindings = &binding;
  MHG_VK(vkCreateDescriptorSetLayout(device, &sli, nullptr, setLayout_.replace(device)));
  layout_ = detail::createPipelineLayout(device, {setLayout_}, {VK_SHADER_STAGE_FRAGMENT_BIT, 0, 16});
  {
    const vk::ShaderModule vert =
        detail::createShader(device, shaders::fullscreenVert.words, shaders::fullscreenVert.bytes);
    const vk::ShaderModule frag =
        detail::createShader(device, shaders::compositeFrag.words, shaders::compositeFrag.bytes);
    VkPipelineColorBlendAttachmentState opaque{};
    opaque.colorWriteMask = 0xf;
    pipeline_ = detail::createGraphicsPipeline(device, layout_, renderPass_, vert, frag, opaque);
  }

  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, kSlots};
  VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dpi.maxSets = kSlots;
  dpi.poolSizeCount = 1;
  dpi.pPoolSizes = &size;
  MHG_VK(vkCreateDescriptorPool(device, &dpi, nullptr, pool_.replace(device)));
  std::array<VkDescriptorSetLayout, kSlots> layouts;
  layouts.fill(setLayout_);
  VkDescriptorSetAllocateInfo dai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  dai.descriptorPool = pool_;
  dai.descriptorSetCount = kSlots;
  dai.pSetLayouts = layouts.data();
  MHG_VK(vkAllocateDescriptorSets(device, &dai, sets_.data()));
  VkSamplerCreateInfo sci{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  sci.magFilter = sci.minFilter = VK_FILTER_NEAREST;
  sci.addressModeU = sci.addressModeV = sci.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  MHG_VK(vkCreateSampler(device, &sci, nullptr, sampler_.replace(device)));
}

// The members release their objects once the device is done with them.
Compositor::~Compositor() { vkDeviceWaitIdle(context_.device()); }

vk::Framebuffer Compositor::framebuffer(VkImageView view, VkExtent2D extent) const {
  VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fci.renderPass = renderPass_;
  fci.attachmentCount = 1;
  fci.pAttachments = &view;
  fci.width = extent.width;
  fci.height = extent.height;
  fci.layers = 1;
  vk::Framebuffer fb;
  MHG_VK(vkCreateFramebuffer(context_.device(), &fci, nullptr, fb.replace(context_.device())));
  return fb;
}

void Compositor::begin(VkCommandBuffer cmd, VkFramebuffer framebuffer, VkExtent2D extent, const SplatTarget& image,
                       const Vec3f& background, uint32_t slot) {
  if (slot >= kSlots) throw VulkanError("compositor slot " + std::to_string(slot) + " of " + std::to_string(kSlots));
  if (image.width() != static_cast<int>(extent.width) || image.height() != static_cast<int>(extent.height))
    throw VulkanError("the splat image must have the size of the image it is composited into");
  if (image.view() != bound_[slot]) {
    // Safe to rewrite: the caller's previous frame in this slot has finished.
    VkDescriptorImageInfo info{sampler_, image.view(), SplatTarget::kLayout};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = sets_[slot];
    w.dstBinding = 0;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    w.pImageInfo = &info;
    vkUpdateDescriptorSets(context_.device(), 1, &w, 0, nullptr);
    bound_[slot] = image.view();
  }
  VkClearValue clear{};
  VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  rbi.renderPass = renderPass_;
  rbi.framebuffer = framebuffer;
  rbi.renderArea = {{0, 0}, extent};
  rbi.clearValueCount = 1;
  rbi.pClearValues = &clear;
  vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
  const VkViewport viewport{0, 0, static_cast<float>(extent.width), static_cast<float>(extent.height), 0, 1};
  vkCmdSetViewport(cmd, 0, 1, &viewport);
  vkCmdSetScissor(cmd, 0, 1, &rbi.renderArea);
  const float push[4] = {background.x(), background.y(), background.z(), isSrgb(format_) ? 1.0f : 0.0f};
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &sets_[slot], 0, nullptr);
  vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof push, push);
  vkCmdDraw(cmd, 3, 1, 0, 0);
}

void Compositor::end(VkCommandBuffer cmd) { vkCmdEndRenderPass(cmd); }

}  // namespace mhg::render
