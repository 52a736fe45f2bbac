#pragma once
// A target's buffers for the compute raster (shaders/tile_bin.comp, raster.comp), sized by the
// target's tiles; the entry list grows to what a frame needs.
#include <vulkan/vulkan.h>

#include <cstdint>

#include "mhg/render/vk_handle.h"
#include "pipelines.h"
#include "resources.h"

namespace mhg::render::detail {

struct TileBins {
  uint32_t tilesX = 0, tilesY = 0;
  uint32_t chunks = 0, maxChunks = 0;  // of the binning walk, this frame and at most
  Buffer counts;                       // per (tile, chunk): counts, then list offsets, then list ends
  Buffer entries;                      // the tiles' lists of tile entries, one after another
  Buffer info;                         // host-visible, from the last frame: pairs, wrapped, visible, truncated
  vk::BufferView entryTexels;          // `entries` as RGBA32UI texels, for the raster
  Buffer sorted;                       // the visible splats in depth order, for the walk
  vk::BufferView sortedTexels;         // `sorted` as RGBA32UI texels
  vk::DescriptorPool pool;
  VkDescriptorSet set = VK_NULL_HANDLE;

  uint32_t capacity() const { return static_cast<uint32_t>(entries.size() / kEntryBytes); }
  uint32_t tiles() const { return tilesX * tilesY; }
};

}  // namespace mhg::render::detail
