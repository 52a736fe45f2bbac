#pragma once
// The splat pipeline's Vulkan objects: one pipeline layout shared by every pass (set 0: the
// scene's buffers; set 1: a target's compute-raster image and tile lists), the compute
// pipelines (transform, project, radix sort, pick, tile binning and blending) and the quad
// pipeline.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <vector>

#include "mhg/render/vk_handle.h"

namespace mhg::render::shaders {
struct Code;
}

namespace mhg::render::detail {

constexpr uint32_t kBindingCount = 17;     // set 0, see shaders/common.glsl
constexpr uint32_t kStorageBindings = 12;  // set 0's storage buffers; then texels (common.glsl)
constexpr uint32_t kTargetBindingCount = 7;
constexpr uint32_t kEntryTexelsBinding = 4;   // BINDING_ENTRY_TEXELS
constexpr uint32_t kSortedTexelsBinding = 6;  // BINDING_SORTED_TEXELS
// Set 0's texel bindings (BINDING_SPLAT_TEXELS ... BINDING_SH_TEXELS).
enum TexelBinding : uint32_t { kSplatTexels = 12, kOrderTexels, kGaussianTexels, kWorldTexels, kShTexels };
// The project pass's flags (project.comp's FLAG_*).
constexpr uint32_t kFlagColorByNode = 1, kFlagHighlight = 2,
                   kFlagCountTiles = 4;        // the compute raster's pair count
constexpr uint32_t kRasterTile = 8;            // RASTER_TILE
constexpr uint32_t kRasterTilesPerGroup = 16;  // RASTER_TILES_PER_GROUP
constexpr uint32_t kSplatBytes = 64;           // a Splat (common.glsl)
constexpr uint32_t kBinnedBytes = 48;          // a binned splat (common.glsl: BINNED_TEXELS, RGBA32UI)
constexpr uint32_t kEntryTexels = 2;           // ENTRY_TEXELS, RGBA32UI
constexpr uint32_t kEntryBytes = 16 * kEntryTexels;
constexpr uint32_t kMaxBinChunks = 256;  // chunks of the binning walk, at most
// 32, not 16: chunks of equal splat counts hold unequal pairs (the nearest splats are the
// largest), and the longest chunk sets the walk's time (30K at 720p: count and fill 3.4 ms in
// 16 chunks, 1.8 in 32, the scan 0.5 ms longer).
constexpr uint32_t kMinBinChunks = 32;
static_assert(kMinBinChunks % 4 == 0, "tile_runs.comp scans the counts four at a time");
constexpr uint32_t kLoopBudget = 60000;                     // LOOP_BUDGET
constexpr uint32_t kTruncatedWalk = 1, kTruncatedList = 2;  // TRUNCATED_WALK, TRUNCATED_LIST
constexpr uint32_t kBinWorkgroup = 8;                       // tile_bin.comp's local size
constexpr uint32_t kGatherWorkgroup = 64;                   // splat_gather.comp's local size
constexpr uint32_t kScanRun = 64;                           // SCAN_RUN
constexpr uint32_t kScanWorkgroup = 256;                    // RADIX_WORKGROUP
// The CPU devices' sort: runs of keys, at least this many (fewer leave a thread idle, more
// only lengthen the single-workgroup scan of the 256 x runs histogram, a fixed cost that was
// two thirds of a 30K frame's sort with 256 runs).
constexpr uint32_t kMinSerialRuns = 32;
constexpr uint32_t kSerialWorkgroup = 8;  // SERIAL_WORKGROUP
constexpr uint32_t kWorkgroup = 256;
constexpr uint32_t kRadixBlock = 256 * 16;  // RADIX_BLOCK
constexpr uint32_t kPushBytes = 128;
constexpr VkShaderStageFlags kPushStages = VK_SHADER_STAGE_COMPUTE_BIT | VK_SHADER_STAGE_VERTEX_BIT;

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

// tile_runs.comp's and radix_scan.comp's as TILE_SCAN: the counts, where their run sums start
// (the counts in whole runs), and the runs.
struct TileScanPush {
  uint32_t count, sumsAt, runs;
};

struct BinPush {
  uint32_t tilesX, tilesY, capacity;  // capacity: tile entries the list buffer holds
  uint32_t chunks;                    // of the binning walk
};

struct SplatPipelines {
  // `texelReads`: the projection reads its inputs as texels (for CPU devices), and with
  // `subgroupCounts` adds to the draw's counters once a subgroup (where the device can).
  SplatPipelines(VkDevice device, VkRenderPass renderPass, bool texelReads, bool subgroupCounts);

  vk::DescriptorSetLayout setLayout, targetSetLayout;
  vk::PipelineLayout layout;
  vk::DescriptorPool pool;  // the two ping-pong sets of the radix sort
  // The projection for scenes of SH `degree` (compiled for it: a CPU device runs the code of
  // every degree under masks otherwise); not while a frame that uses it is in flight.
  void useShDegree(VkDevice device, uint32_t degree);

  vk::Pipeline transform, project, histogram, scan, scatter, pick, splat;
  vk::Pipeline splatGather, tileCount, tileRunSums, tileScan, tileRunOffsets, tileFill, raster;  // the compute raster
  vk::Pipeline serialHistogram, serialScatter;  // the CPU devices' sort
 private:
  const shaders::Code* projectCode_ = nullptr;
  uint32_t projectDegree_ = 0;
};

// A render pass with one colour attachment, cleared, ending in `finalLayout`.
vk::RenderPass createColorPass(VkDevice device, VkFormat format, VkImageLayout finalLayout,
                               const std::vector<VkSubpassDependency>& dependencies);

// Render pass of the splat target: one RGBA16F colour attachment, cleared to zero, left ready
// to be sampled or copied.
vk::RenderPass createSplatRenderPass(VkDevice device, VkFormat format);

// A pipeline layout of descriptor-set layouts (sets 0, 1, ...) and one push-constant range.
vk::PipelineLayout createPipelineLayout(VkDevice device, const std::vector<VkDescriptorSetLayout>& setLayouts,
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
