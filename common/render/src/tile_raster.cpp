// The compute raster path of SplatRenderer: copy the visible splats into depth order, bin them
// into tiles, then blend each tile in one workgroup (shaders/splat_gather.comp, tile_bin.comp,
// tile_runs.comp and radix_scan.comp as TILE_SCAN, raster.comp).
#include <algorithm>
#include <string>

#include "pipelines.h"
#include "scene_buffers.h"
#include "tile_bins.h"
#include "vk_check.h"

namespace mhg::render {
namespace {

using detail::Buffer;

constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
constexpr VkDeviceSize kInitialEntries = 1u << 20;
constexpr uint64_t kMaxTileSlots = 1u << 23;  // 32 MiB of tile counts

// Chunks for a walk of about `steps` (visible splats plus pairs): each well inside the loop
// budget, since splats are not spread evenly; a power of two, so a scan block holds whole tiles.
uint32_t chunksFor(uint64_t steps, uint32_t maxChunks) {
  uint32_t chunks = detail::kMinBinChunks;
  while (chunks < maxChunks && steps > uint64_t{chunks} * detail::kLoopBudget / 2) chunks *= 2;
  return chunks;
}

std::string mib(VkDeviceSize bytes) { return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB"; }

// The tile entries and their texel view, for `entries` of them.
void makeEntries(const VulkanContext& context, detail::TileBins& bins, VkDeviceSize entries) {
  bins.entryTexels.reset();
  bins.entries =
      Buffer(context, detail::kEntryBytes * entries, kStorage | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT, false);
  bins.entryTexels = detail::createTexelView(context.device(), bins.entries.handle(), VK_FORMAT_R32G32B32A32_UINT);
}

// The depth-ordered copy of the splats as binned splats, for `splats` of them.
void makeSorted(const VulkanContext& context, detail::TileBins& bins, VkDeviceSize splats) {
  bins.sortedTexels.reset();
  bins.sorted = Buffer(context, std::max<VkDeviceSize>(16, VkDeviceSize{detail::kBinnedBytes} * splats),
                       kStorage | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT, false);
  bins.sortedTexels = detail::createTexelView(context.device(), bins.sorted.handle(), VK_FORMAT_R32G32B32A32_UINT);
}

void writeSet(VkDevice device, VkDescriptorSet set, const SplatTarget& target, const detail::TileBins& bins) {
  const VkDescriptorImageInfo image{VK_NULL_HANDLE, target.view(), VK_IMAGE_LAYOUT_GENERAL};
  // Set 1's bindings in order (common.glsl): image, counts, entries, info, entry texels, sorted
  // splats, sorted texels.
  const Buffer* buffers[detail::kTargetBindingCount] = {nullptr, &bins.counts, &bins.entries, &bins.info,
                                                        nullptr, &bins.sorted, nullptr};
  const VkBufferView* views[detail::kTargetBindingCount] = {
      nullptr, nullptr, nullptr, nullptr, bins.entryTexels.ptr(), nullptr, bins.sortedTexels.ptr()};
  VkDescriptorBufferInfo infos[detail::kTargetBindingCount];
  VkWriteDescriptorSet writes[detail::kTargetBindingCount];
  for (uint32_t b = 0; b < detail::kTargetBindingCount; ++b) {
    writes[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[b].dstSet = set;
    writes[b].dstBinding = b;
    writes[b].descriptorCount = 1;
    if (b == 0) {
      writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
      writes[b].pImageInfo = &image;
    } else if (views[b]) {
      writes[b].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
      writes[b].pTexelBufferView = views[b];
    } else {
      infos[b] = {buffers[b]->handle(), 0, VK_WHOLE_SIZE};
      writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[b].pBufferInfo = &infos[b];
    }
  }
  vkUpdateDescriptorSets(device, detail::kTargetBindingCount, writes, 0, nullptr);
}

void computeToCompute(VkCommandBuffer cmd) {
  detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                        VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
}

}  // namespace

bool SplatRenderer::fitBins(SplatTarget& target) {
  const VkDevice device = context_.device();
  const VkPhysicalDeviceLimits& limits = context_.properties().limits;
  const VkDeviceSize limit = limits.maxStorageBufferRange;
  // Tile entries the lists can hold at most: a storage buffer, read as a texel buffer.
  const VkDeviceSize maxEntries =
      std::min<VkDeviceSize>(limit / detail::kEntryBytes, limits.maxTexelBufferElements / detail::kEntryTexels);
  if (!target.bins_) {
    auto bins = std::make_unique<detail::TileBins>();
    bins->tilesX = detail::groups(target.width(), detail::kRasterTile);
    bins->tilesY = detail::groups(target.height(), detail::kRasterTile);
    // At most kMaxTileSlots (tile, chunk) counts: a large view walks in fewer chunks at most.
    bins->maxChunks = detail::kMaxBinChunks;
    while (bins->maxChunks > detail::kMinBinChunks && uint64_t{bins->tiles()} * bins->maxChunks > kMaxTileSlots)
      bins->maxChunks /= 2;
    bins->chunks = chunksFor(4 * count_, bins->maxChunks);
    // The counts in whole scan runs, then their run sums.
    const VkDeviceSize slots = VkDeviceSize{bins->tiles()} * bins->maxChunks;
    const VkDeviceSize countBytes = VkDeviceSize{4} * (detail::kScanRun + 1) * detail::groups(slots, detail::kScanRun);
    if (countBytes > limit)
      throw VulkanError("a " + std::to_string(target.width()) + "x" + std::to_string(target.height()) + " view needs " +
                        mib(countBytes) + " of tile counts for the compute raster; this device allows " + mib(limit) +
                        " (maxStorageBufferRange)");
    bins->counts = Buffer(context_, countBytes, kStorage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, false);
    makeEntries(context_, *bins, std::min(maxEntries, std::max(kInitialEntries, VkDeviceSize{4} * count_)));
    makeSorted(context_, *bins, count_);
    bins->info = Buffer(context_, 16, kStorage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
    const VkDescriptorPoolSize sizes[3] = {{VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1},
                                           {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 4},
                                           {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 2}};
    VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    dpi.maxSets = 1;
    dpi.poolSizeCount = 3;
    dpi.pPoolSizes = sizes;
    MHG_VK(vkCreateDescriptorPool(device, &dpi, nullptr, bins->pool.replace(device)));
    VkDescriptorSetAllocateInfo dai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    dai.descriptorPool = bins->pool;
    dai.descriptorSetCount = 1;
    dai.pSetLayouts = pipelines_->targetSetLayout.ptr();
    MHG_VK(vkAllocateDescriptorSets(device, &dai, &bins->set));
    writeSet(device, bins->set, target, *bins);
    target.bins_ = std::move(bins);
    return false;
  }

  detail::TileBins& bins = *target.bins_;
  if (bins.sorted.size() < VkDeviceSize{detail::kBinnedBytes} * count_) {  // a larger scene since the last frame
    vkDeviceWaitIdle(device);
    makeSorted(context_, bins, count_);
    writeSet(device, bins.set, target, bins);
  }
  // What the target's last frame needed (the host reads it once that frame is done).
  const auto* info = static_cast<const uint32_t*>(bins.info.mapped());
  const uint64_t needed = info[1] ? uint64_t{1} << 32 : info[0];
  const std::string view = std::to_string(target.width()) + "x" + std::to_string(target.height()) + " view of " +
                           std::to_string(count_) + " Gaussians";
  if (cpuDevice_ && (info[3] & detail::kTruncatedList))
    throw VulkanError("a tile of this " + view + " holds over " + std::to_string(detail::kLoopBudget) + " splats; " +
                      context_.deviceName() + " ends a shader's loops after 65535 iterations: use the graphics raster");
  if (cpuDevice_ && (info[3] & detail::kTruncatedWalk)) {  // walk in shorter chunks, and draw again
    if (bins.chunks >= bins.maxChunks)
      throw VulkanError("binning this " + view + " takes over " + std::to_string(detail::kLoopBudget) +
                        " steps a chunk in " + std::to_string(bins.chunks) + " chunks; " + context_.deviceName() +
                        " ends a shader's loops after 65535 iterations: use the graphics raster");
    bins.chunks *= 2;
    return true;
  }
  bins.chunks = std::max(bins.chunks, chunksFor(uint64_t{info[0]} + info[2], bins.maxChunks));
  if (needed <= bins.capacity()) return false;
  if (needed > maxEntries)
    throw VulkanError("this " + view + " needs " + (info[1] ? std::string("over 4 billion") : std::to_string(needed)) +
                      " tile entries (" + mib(detail::kEntryBytes * needed) +
                      ") for the compute raster; this device allows " + std::to_string(maxEntries) + " (" + mib(limit) +
                      ", maxStorageBufferRange; " + std::to_string(limits.maxTexelBufferElements) +
                      " texels, maxTexelBufferElements): draw fewer or smaller splats, or use the graphics raster");
  vkDeviceWaitIdle(device);  // the set is not in use while it changes
  makeEntries(context_, bins, std::min(maxEntries, needed + needed / 2));
  writeSet(device, bins.set, target, bins);
  return true;
}

void SplatRenderer::recordTiles(VkCommandBuffer cmd, SplatTarget& target) {
  fitBins(target);
  const detail::TileBins& bins = *target.bins_;
  const detail::BinPush push{bins.tilesX, bins.tilesY, bins.capacity(), bins.chunks};
  const VkDescriptorSet sets[2] = {scene_->sets[0], bins.set};
  const VkPipelineLayout layout = pipelines_->layout;

  // The last raster into this target is done with its lists, and whatever sampled or copied
  // the image is done with it.
  detail::afterPreviousReads(cmd);
  // Only this frame's counts, not the whole buffer sized for the most chunks (14.7 MB at
  // 720p); their run sums are written, not added to.
  vkCmdFillBuffer(cmd, bins.counts.handle(), 0, VkDeviceSize{4} * bins.tiles() * bins.chunks, 0);
  vkCmdFillBuffer(cmd, bins.info.handle(), 0, VK_WHOLE_SIZE, 0);
  detail::imageBarrier(
      cmd, target.image(), VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL,
      VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0,
      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT);
  detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                        VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                        VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 2, sets, 0, nullptr);

  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines_->splatGather);
  vkCmdDispatch(cmd, std::max<uint32_t>(1, detail::groups(count_, detail::kGatherWorkgroup)), 1, 1);
  computeToCompute(cmd);

  vkCmdPushConstants(cmd, layout, detail::kPushStages, 0, sizeof push, &push);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines_->tileCount);
  vkCmdDispatch(cmd, detail::groups(bins.chunks, detail::kBinWorkgroup), 1, 1);
  computeToCompute(cmd);

  // The counts' exclusive scan: each run's sum, the run sums' scan (one workgroup), each run
  // from its offset.
  const uint32_t slots = bins.tiles() * bins.chunks, runs = detail::groups(slots, detail::kScanRun);
  const detail::TileScanPush scan{slots, runs * detail::kScanRun, runs};
  vkCmdPushConstants(cmd, layout, detail::kPushStages, 0, sizeof scan, &scan);
  for (auto [pipeline, count] :
       {std::pair{pipelines_->tileRunSums.get(), detail::groups(runs, detail::kScanWorkgroup)},
        std::pair{pipelines_->tileScan.get(), 1u},
        std::pair{pipelines_->tileRunOffsets.get(), detail::groups(runs, detail::kScanWorkgroup)}}) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    vkCmdDispatch(cmd, count, 1, 1);
    computeToCompute(cmd);
  }

  vkCmdPushConstants(cmd, layout, detail::kPushStages, 0, sizeof push, &push);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines_->tileFill);
  vkCmdDispatch(cmd, detail::groups(bins.chunks, detail::kBinWorkgroup), 1, 1);
  computeToCompute(cmd);

  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines_->raster);
  vkCmdDispatch(cmd, detail::groups(bins.tilesX, detail::kRasterTilesPerGroup), bins.tilesY, 1);
  detail::imageBarrier(
      cmd, target.image(), VK_IMAGE_LAYOUT_GENERAL, SplatTarget::kLayout, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
      VK_ACCESS_SHADER_WRITE_BIT,
      VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
      VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT);
  // The pair count, for fitBins once the frame is done.
  detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                        VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
}

}  // namespace mhg::render
