#pragma once
// The splat pipeline's Vulkan objects: one descriptor-set layout shared by every pass, the
// compute pipelines (transform, project, radix sort, pick) and the quad pipeline.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <vector>

#include "mhg/render/vk_handle.h"

namespace mhg::render::detail {

constexpr uint32_t kBindingCount = 12;  // see shaders/common.glsl
constexpr uint32_t kWorkgroup = 256;
constexpr uint32_t kRadixBlock = 256 * 16;  // RADIX_BLOCK
constexpr uint32_t kPushBytes = 128;

struct ProjectPush {
  float worldToCamera[16];  // column-major
  float intrinsics[4];
  float eye[4];
  float limits[4];
  uint32_t counts[4];
};
static_assert(sizeof(ProjectPush) <= kPushBytes);

struct SortPush {
  uint32_t shift, count, blocks;
};

struct SplatPipelines {
  SplatPipelines(VkDevice device, VkRenderPass renderPass);

  vk::DescriptorSetLayout setLayout;
  vk::PipelineLayout layout;
  vk::DescriptorPool pool;  // the two ping-pong sets of the radix sort
  vk::Pipeline transform, project, histogram, scan, scatter, pick, splat;
};

// A render pass with one colour attachment, cleared, ending in `finalLayout`.
vk::RenderPass createColorPass(VkDevice device, VkFormat format, VkImageLayout finalLayout,
                               const std::vector<VkSubpassDependency>& dependencies);

// Render pass of the splat target: one RGBA16F colour attachment, cleared to zero, left ready
// to be sampled or copied.
vk::RenderPass createSplatRenderPass(VkDevice device, VkFormat format);

// A pipeline layout of one descriptor-set layout and one push-constant range.
vk::PipelineLayout createPipelineLayout(VkDevice device, VkDescriptorSetLayout setLayout,
                                        const VkPushConstantRange& push);

// The front-to-back "under" blend: dst += (1 - dst.a) * src, with src premultiplied.
VkPipelineColorBlendAttachmentState underBlend();

// A graphics pipeline without vertex input drawing into one colour attachment with dynamic
// viewport and scissor.
vk::Pipeline createGraphicsPipeline(VkDevice device, VkPipelineLayout layout, VkRenderPass renderPass,
                                    VkShaderModule vert, VkShaderModule frag,
                                    const VkPipelineColorBlendAttachmentState& blend,
                                    VkPrimitiveTopology topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST);

}  // namespace mhg::render::detail
