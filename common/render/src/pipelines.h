#pragma once
// The splat pipeline's Vulkan objects: one descriptor-set layout shared by every pass, the
// compute pipelines (transform, project, radix sort, pick) and the quad pipeline.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <vector>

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
  ~SplatPipelines();
  SplatPipelines(const SplatPipelines&) = delete;
  SplatPipelines& operator=(const SplatPipelines&) = delete;
  void release();

  VkDevice device;
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;  // the two ping-pong sets of the radix sort
  VkPipeline transform = VK_NULL_HANDLE, project = VK_NULL_HANDLE, histogram = VK_NULL_HANDLE,
             scan = VK_NULL_HANDLE, scatter = VK_NULL_HANDLE, pick = VK_NULL_HANDLE, splat = VK_NULL_HANDLE;
};

// A render pass with one colour attachment, cleared, ending in `finalLayout`.
VkRenderPass createColorPass(VkDevice device, VkFormat format, VkImageLayout finalLayout,
                             const std::vector<VkSubpassDependency>& dependencies);

// Render pass of the splat target: one RGBA16F colour attachment, cleared to zero, left ready
// to be sampled or copied.
VkRenderPass createSplatRenderPass(VkDevice device, VkFormat format);

// The front-to-back "under" blend: dst += (1 - dst.a) * src, with src premultiplied.
VkPipelineColorBlendAttachmentState underBlend();

// A graphics pipeline without vertex input drawing into one colour attachment with dynamic
// viewport and scissor.
VkPipeline createGraphicsPipeline(VkDevice device, VkPipelineLayout layout, VkRenderPass renderPass,
                                  VkShaderModule vert, VkShaderModule frag,
                                  const VkPipelineColorBlendAttachmentState& blend,
                                  VkPrimitiveTopology topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST);

}  // namespace mhg::render::detail
