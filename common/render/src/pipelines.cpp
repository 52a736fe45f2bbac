#include "pipelines.h"

#include "resources.h"
#include "shaders.h"
#include "vk_check.h"

namespace mhg::render::detail {
namespace {

vk::Pipeline computePipeline(VkDevice device, VkPipelineLayout layout, const shaders::Code& code,
                             const VkSpecializationInfo* specialization = nullptr) {
  const vk::ShaderModule module = createShader(device, code.words, code.bytes);
  VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  ci.stage.module = module;
  ci.stage.pName = "main";
  ci.stage.pSpecializationInfo = specialization;
  ci.layout = layout;
  vk::Pipeline pipeline;
  MHG_VK(vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &ci, nullptr, pipeline.replace(device)));
  return pipeline;
}

}  // namespace

vk::RenderPass createColorPass(VkDevice device, VkFormat format, VkImageLayout finalLayout,
                               const std::vector<VkSubpassDependency>& dependencies) {
  VkAttachmentDescription color{};
  color.format = format;
  color.samples = VK_SAMPLE_COUNT_1_BIT;
  color.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  color.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  color.finalLayout = finalLayout;
  VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &ref;
  VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  ci.attachmentCount = 1;
  ci.pAttachments = &color;
  ci.subpassCount = 1;
  ci.pSubpasses = &subpass;
  ci.dependencyCount = static_cast<uint32_t>(dependencies.size());
  ci.pDependencies = dependencies.data();
  vk::RenderPass pass;
  MHG_VK(vkCreateRenderPass(device, &ci, nullptr, pass.replace(device)));
  return pass;
}

vk::RenderPass createSplatRenderPass(VkDevice device, VkFormat format) {
  // In: the previous frame's sampling or copy of the image. Out: sampling or copying the
  // finished image.
  VkSubpassDependency in{};
  in.srcSubpass = VK_SUBPASS_EXTERNAL;
  in.dstSubpass = 0;
  in.srcStageMask = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT |
                    VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  in.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  in.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_COLOR_ATTACHMENT_READ_BIT;
  VkSubpassDependency out{};
  out.srcSubpass = 0;
  out.dstSubpass = VK_SUBPASS_EXTERNAL;
  out.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  out.dstStageMask = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  out.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  out.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT;
  return createColorPass(device, format, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, {in, out});
}

VkPipelineColorBlendAttachmentState underBlend() {
  VkPipelineColorBlendAttachmentState b{};
  b.blendEnable = VK_TRUE;
  b.srcColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA;
  b.dstColorBlendFactor = VK_BLEND_FACTOR_ONE;
  b.colorBlendOp = VK_BLEND_OP_ADD;
  b.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA;
  b.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
  b.alphaBlendOp = VK_BLEND_OP_ADD;
  b.colorWriteMask =
      VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  return b;
}

vk::Pipeline createGraphicsPipeline(VkDevice device, VkPipelineLayout layout, VkRenderPass renderPass,
                                    VkShaderModule vert, VkShaderModule frag,
                                    const VkPipelineColorBlendAttachmentState& blend, VkPrimitiveTopology topology) {
  VkPipelineShaderStageCreateInfo stages[2]{};
  stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
               nullptr,
               0,
               VK_SHADER_STAGE_VERTEX_BIT,
               vert,
               "main",
               nullptr};
  stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
               nullptr,
               0,
               VK_SHADER_STAGE_FRAGMENT_BIT,
               frag,
               "main",
               nullptr};
  VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  assembly.topology = topology;
  VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  viewport.viewportCount = 1;
  viewport.scissorCount = 1;
  VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  raster.polygonMode = VK_POLYGON_MODE_FILL;
  raster.cullMode = VK_CULL_MODE_NONE;
  raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  raster.lineWidth = 1.0f;
  VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
  VkPipelineColorBlendStateCreateInfo blendState{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  blendState.attachmentCount = 1;
  blendState.pAttachments = &blend;
  const VkDynamicState dynamic[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dynamicState{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
  dynamicState.dynamicStateCount = 2;
  dynamicState.pDynamicStates = dynamic;
  VkGraphicsPipelineCreateInfo ci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
  ci.stageCount = 2;
  ci.pStages = stages;
  ci.pVertexInputState = &vertexInput;
  ci.pInputAssemblyState = &assembly;
  ci.pViewportState = &viewport;
  ci.pRasterizationState = &raster;
  ci.pMultisampleState = &multisample;
  ci.pColorBlendState = &blendState;
  ci.pDynamicState = &dynamicState;
  ci.layout = layout;
  ci.renderPass = renderPass;
  vk::Pipeline pipeline;
  MHG_VK(vkCreateGraphicsPipelines(device, VK_NULL_HANDLE, 1, &ci, nullptr, pipeline.replace(device)));
  return pipeline;
}

vk::PipelineLayout createPipelineLayout(VkDevice device, const std::vector<VkDescriptorSetLayout>& setLayouts,
                                        const VkPushConstantRange& push) {
  VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pli.setLayoutCount = static_cast<uint32_t>(setLayouts.size());
  pli.pSetLayouts = setLayouts.data();
  pli.pushConstantRangeCount = 1;
  pli.pPushConstantRanges = &push;
  vk::PipelineLayout layout;
  MHG_VK(vkCreatePipelineLayout(device, &pli, nullptr, layout.replace(device)));
  return layout;
}

SplatPipelines::SplatPipelines(VkDevice device, VkRenderPass renderPass, bool texelReads, bool subgroupCounts) {
  VkDescriptorSetLayoutBinding bindings[kBindingCount]{};
  for (uint32_t i = 0; i < kBindingCount; ++i)
    bindings[i] = {i,
                   i < kStorageBindings ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER : VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
                   1, VK_SHADER_STAGE_COMPUTE_BIT | VK_SHADER_STAGE_VERTEX_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo sli{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  sli.bindingCount = kBindingCount;
  sli.pBindings = bindings;
  MHG_VK(vkCreateDescriptorSetLayout(device, &sli, nullptr, setLayout.replace(device)));
  VkDescriptorSetLayoutBinding targetBindings[kTargetBindingCount]{};
  targetBindings[0] = {0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  for (uint32_t i = 1; i < kTargetBindingCount; ++i)
    targetBindings[i] = {i,
                         i == kEntryTexelsBinding || i == kSortedTexelsBinding ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER
                                                                               : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                         1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  sli.bindingCount = kTargetBindingCount;
  sli.pBindings = targetBindings;
  MHG_VK(vkCreateDescriptorSetLayout(device, &sli, nullptr, targetSetLayout.replace(device)));

  layout = createPipelineLayout(device, {setLayout, targetSetLayout}, {kPushStages, 0, kPushBytes});

  const VkDescriptorPoolSize sizes[2] = {
      {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2 * kStorageBindings},
      {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 2 * (kBindingCount - kStorageBindings)}};
  VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dpi.maxSets = 2;
  dpi.poolSizeCount = 2;
  dpi.pPoolSizes = sizes;
  MHG_VK(vkCreateDescriptorPool(device, &dpi, nullptr, pool.replace(device)));

  transform = computePipeline(device, layout, shaders::transform);
  projectCode_ = !texelReads      ? &shaders::project
                 : subgroupCounts ? &shaders::projectTexelsSubgroup
                                  : &shaders::projectTexels;
  useShDegree(device, 3);
  histogram = computePipeline(device, layout, shaders::radixHistogram);
  scan = computePipeline(device, layout, shaders::radixScan);
  scatter = computePipeline(device, layout, shaders::radixScatter);
  pick = computePipeline(device, layout, shaders::pick);
  splatGather = computePipeline(device, layout, shaders::splatGather);
  tileCount = computePipeline(device, layout, shaders::tileCount);
  tileRunSums = computePipeline(device, layout, shaders::tileRunSums);
  tileScan = computePipeline(device, layout, shaders::tileScan);
  tileRunOffsets = computePipeline(device, layout, shaders::tileRunOffsets);
  tileFill = computePipeline(device, layout, shaders::tileFill);
  raster = computePipeline(device, layout, shaders::raster);
  serialHistogram = computePipeline(device, layout, shaders::serialHistogram);
  serialScatter = computePipeline(device, layout, shaders::serialScatter);
  const vk::ShaderModule vert = createShader(device, shaders::splatVert.words, shaders::splatVert.bytes);
  const vk::ShaderModule frag = createShader(device, shaders::splatFrag.words, shaders::splatFrag.bytes);
  splat = createGraphicsPipeline(device, layout, renderPass, vert, frag, underBlend());
}

void SplatPipelines::useShDegree(VkDevice device, uint32_t degree) {
  if (project && degree == projectDegree_) return;
  const VkSpecializationMapEntry entry{0, 0, sizeof degree};  // project.comp's SH_DEGREE
  const VkSpecializationInfo specialization{1, &entry, sizeof degree, &degree};
  project = computePipeline(device, layout, *projectCode_, &specialization);
  projectDegree_ = degree;
}

}  // namespace mhg::render::detail
