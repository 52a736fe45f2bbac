#pragma once
// The scene's buffers on the device and the descriptor sets that bind them (set 0).
#include "mhg/render/splat_renderer.h"
#include "resources.h"

namespace mhg::render {

struct SplatRenderer::SceneBuffers {
  detail::Buffer gaussians, sh, nodes, world, splats, keys[2], values[2], histogram, draw, pick;
  // Texel views (common.glsl): the compute raster's of splats and values[0]; a CPU device's
  // projection's of gaussians, world and sh.
  vk::BufferView splatTexels, orderTexels, gaussianTexels, worldTexels, shTexels;
  VkDescriptorSet sets[2] = {VK_NULL_HANDLE, VK_NULL_HANDLE};  // sets[p]: sort pass p reads keys[p]
  // The sort's blocks: a GPU's workgroups of RADIX_BLOCK keys, or a CPU device's runs of keys
  // (radix_serial.comp); the histogram holds 256 counts for each.
  uint32_t blocks = 0;
};

}  // namespace mhg::render
