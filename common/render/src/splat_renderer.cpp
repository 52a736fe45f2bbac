#include "mhg/render/splat_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include "mhg/math/half.h"
#include "mhg/math/parallel.h"
#include "pipelines.h"
#include "resources.h"
#include "scene_buffers.h"
#include "vk_check.h"

namespace mhg::render {
namespace {

using detail::afterPreviousReads;
using detail::Buffer;
using detail::groups;
using detail::kPushStages;

enum Query : uint32_t { kStart, kTransformed, kProjected, kSorted, kRastered, kQueryCount };
constexpr VkDeviceSize kGaussianBytes = 48, kWorldBytes = 32, kNodeFloats = 12;
using detail::kSplatBytes;
constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
constexpr VkBufferUsageFlags kTexels = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;

float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

float bitsAsFloat(uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

// The draw buffer before projection (common.glsl's Draw): vertexCount, instanceCount, first
// vertex, first instance, then the compute raster's tile pairs and their overflow flag.
constexpr uint32_t kEmptyDraw[6] = {0, 1, 0, 0, 0, 0};

std::string mib(VkDeviceSize bytes) { return std::to_string(bytes / (1024 * 1024)) + " MiB"; }

// Runs of the CPU devices' sort for n keys: as few as keep both threads busy, each within the
// loop budget of CPU devices.
uint32_t serialRuns(size_t n) {
  uint32_t runs = detail::kMinSerialRuns;
  while ((n + runs - 1) / runs > detail::kLoopBudget) runs *= 2;
  return runs;
}

}  // namespace

const char* rasterPathName(RasterPath path) {
  switch (path) {
    case RasterPath::Graphics:
      return "graphics";
    case RasterPath::Compute:
      return "compute";
    case RasterPath::Auto:
      break;
  }
  return "auto";
}

std::optional<RasterPath> parseRasterPath(const std::string& name) {
  for (RasterPath p : {RasterPath::Auto, RasterPath::Graphics, RasterPath::Compute})
    if (name == rasterPathName(p)) return p;
  return std::nullopt;
}

std::string rasterPathProblem(const std::string& name) {
  return parseRasterPath(name) ? "" : "'" + name + "' is not auto, compute or graphics";
}

SplatRenderer::SplatRenderer(VulkanContext& context, RasterPath path) : context_(context), path_(path) {
  const VkDevice device = context_.device();
  VkFormatProperties format{};
  vkGetPhysicalDeviceFormatProperties(context_.physicalDevice(), SplatTarget::kFormat, &format);
  const bool storage = format.optimalTilingFeatures & VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT;
  if (path_ == RasterPath::Compute && !storage)
    throw VulkanError("the compute raster writes RGBA16F storage images, which " + context_.deviceName() +
                      " does not support; use the graphics raster");
  // Measured on lavapipe (docs/BENCHMARKS.md): the compute path wins where triangle setup
  // is software. GPUs blend quads in fixed-function hardware.
  cpuDevice_ = context_.properties().deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
  if (path_ == RasterPath::Auto) path_ = storage && cpuDevice_ ? RasterPath::Compute : RasterPath::Graphics;
  // The sort and projection a CPU device wants, or a GPU's: MHG_RENDER_STRATEGY=gpu|cpu picks
  // them whatever the device is (so a GPU's shaders are tested on lavapipe).
  cpuStrategies_ = cpuDevice_;
  if (const char* s = std::getenv("MHG_RENDER_STRATEGY"); s && *s) {
    if (std::strcmp(s, "gpu") != 0 && std::strcmp(s, "cpu") != 0)
      throw VulkanError("MHG_RENDER_STRATEGY is '" + std::string(s) + "'; it takes gpu or cpu");
    cpuStrategies_ = std::strcmp(s, "cpu") == 0;
  }
  renderPass_ = detail::createSplatRenderPass(device, SplatTarget::kFormat);
  pipelines_ =
      std::make_unique<detail::SplatPipelines>(device, renderPass_, cpuStrategies_, context_.subgroupArithmetic());
  uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(context_.physicalDevice(), &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(context_.physicalDevice(), &n, families.data());
  timestamps_ = families[context_.queueFamily()].timestampValidBits > 0;
  if (timestamps_) {
    VkQueryPoolCreateInfo qci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qci.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qci.queryCount = kQueryCount * kMaxTimedViews;
    MHG_VK(vkCreateQueryPool(device, &qci, nullptr, queries_.replace(device)));
  }
  setScene(GaussianCloud{}, {});
}

// The members release their objects once the device is done with them.
SplatRenderer::~SplatRenderer() { vkDeviceWaitIdle(context_.device()); }

void SplatRenderer::setScene(const GaussianCloud& cloud, const std::vector<Vec3f>& nodeColors) {
  if (const std::string problem = cloud.validate(); !problem.empty()) throw VulkanError("invalid scene: " + problem);
  const size_t n = cloud.size();
  const int K = shCoefficients(cloud.shDegree);
  const size_t shStride = (3 * K + 3) & ~3;  // floats a Gaussian, whole RGBA texels (sh.glsl's shStride)
  const VkPhysicalDeviceLimits& limits = context_.properties().limits;

  // What the device must hold: check before allocating anything, so a scene that does not fit
  // leaves the current one in place.
  const VkDeviceSize shBytes = 4ull * shStride * n;
  const VkDeviceSize largest = std::max({kGaussianBytes * n, shBytes, kSplatBytes * n});
  if (largest > limits.maxStorageBufferRange)
    throw VulkanError("scene of " + std::to_string(n) + " Gaussians (SH degree " + std::to_string(cloud.shDegree) +
                      ") needs a " + mib(largest) + " storage buffer; this device allows " +
                      mib(limits.maxStorageBufferRange) + " (maxStorageBufferRange)");
  // The largest texel view: the splats (compute raster), the SH (a CPU device's projection).
  const size_t texels = std::max(path_ == RasterPath::Compute ? 4 * n : 0, cpuStrategies_ ? shStride / 4 * n : 0);
  if (texels > limits.maxTexelBufferElements)
    throw VulkanError("scene of " + std::to_string(n) + " Gaussians (SH degree " + std::to_string(cloud.shDegree) +
                      ") needs a view of " + std::to_string(texels) + " texels; this device allows " +
                      std::to_string(limits.maxTexelBufferElements) + " (maxTexelBufferElements)");
  if (groups(n, detail::kWorkgroup) > limits.maxComputeWorkGroupCount[0])
    throw VulkanError("scene of " + std::to_string(n) + " Gaussians exceeds this device's dispatch size (" +
                      std::to_string(uint64_t{limits.maxComputeWorkGroupCount[0]} * detail::kWorkgroup) + ")");

  std::vector<float> gaussians(12 * n), sh(shStride * n, 0.0f);
  const int rest = cloud.restPerGaussian();
  for (size_t i = 0; i < n; ++i) {
    float* g = &gaussians[12 * i];
    for (int c = 0; c < 3; ++c) g[c] = cloud.positions[3 * i + c];
    g[3] = bitsAsFloat(static_cast<uint32_t>(cloud.nodeIds[i]));
    const float* r = &cloud.rotations[4 * i];  // w, x, y, z on disk; x, y, z, w in the shaders
    g[4] = r[1];
    g[5] = r[2];
    g[6] = r[3];
    g[7] = r[0];
    for (int c = 0; c < 3; ++c) g[8 + c] = std::exp(cloud.scales[3 * i + c]);
    g[11] = sigmoid(cloud.opacity[i]);
    float* s = &sh[shStride * i];
    for (int c = 0; c < 3; ++c) s[c] = cloud.fDc[3 * i + c];
    for (int k = 1; k < K; ++k)
      for (int c = 0; c < 3; ++c) s[3 * k + c] = cloud.fRest[rest * i + c * (K - 1) + k - 1];
  }

  vkDeviceWaitIdle(context_.device());
  auto next = std::make_unique<SceneBuffers>();
  auto bytes = [](VkDeviceSize b) { return std::max<VkDeviceSize>(b, 16); };
  const VkBufferUsageFlags upload = kStorage | VK_BUFFER_USAGE_TRANSFER_DST_BIT | kTexels;
  next->gaussians = Buffer(context_, bytes(kGaussianBytes * n), upload, false);
  next->sh = Buffer(context_, bytes(shBytes), upload, false);
  next->nodes = Buffer(context_, bytes(4 * kNodeFloats * nodeColors.size()), kStorage, true);
  next->world = Buffer(context_, bytes(kWorldBytes * n), kStorage | kTexels, false);
  next->splats = Buffer(context_, bytes(kSplatBytes * n), kStorage | kTexels, false);
  for (int p = 0; p < 2; ++p) {
    next->keys[p] = Buffer(context_, bytes(4 * n), kStorage, false);
    next->values[p] = Buffer(context_, bytes(4 * n), kStorage | kTexels, false);
  }
  const VkDevice device = context_.device();
  if (path_ == RasterPath::Compute) {
    next->splatTexels = detail::createTexelView(device, next->splats.handle(), VK_FORMAT_R32G32B32A32_SFLOAT);
    next->orderTexels = detail::createTexelView(device, next->values[0].handle(), VK_FORMAT_R32_UINT);
  }
  if (cpuStrategies_) {
    next->gaussianTexels = detail::createTexelView(device, next->gaussians.handle(), VK_FORMAT_R32G32B32A32_SFLOAT);
    next->worldTexels = detail::createTexelView(device, next->world.handle(), VK_FORMAT_R32G32B32A32_SFLOAT);
    next->shTexels = detail::createTexelView(device, next->sh.handle(), VK_FORMAT_R32G32B32A32_SFLOAT);
  }
  next->blocks = cpuStrategies_ ? serialRuns(n) : std::max<uint32_t>(1, groups(n, detail::kRadixBlock));
  next->histogram = Buffer(context_, 4ull * 256 * next->blocks, kStorage, false);
  next->draw = Buffer(context_, sizeof kEmptyDraw,
                      kStorage | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, false);
  next->pick = Buffer(context_, 16, kStorage, true);
  detail::upload(context_, next->gaussians, gaussians.data(), kGaussianBytes * n);
  detail::upload(context_, next->sh, sh.data(), shBytes);
  // An empty draw until the first frame fills it.
  detail::upload(context_, next->draw, kEmptyDraw, sizeof kEmptyDraw);

  MHG_VK(vkResetDescriptorPool(context_.device(), pipelines_->pool, 0));
  const VkDescriptorSetLayout layouts[2] = {pipelines_->setLayout, pipelines_->setLayout};
  VkDescriptorSetAllocateInfo dai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  dai.descriptorPool = pipelines_->pool;
  dai.descriptorSetCount = 2;
  dai.pSetLayouts = layouts;
  MHG_VK(vkAllocateDescriptorSets(context_.device(), &dai, next->sets));
  for (int p = 0; p < 2; ++p) {
    const Buffer* bound[detail::kStorageBindings] = {
        &next->gaussians, &next->sh,          &next->nodes,         &next->world,     &next->splats, &next->keys[p],
        &next->values[p], &next->keys[1 - p], &next->values[1 - p], &next->histogram, &next->draw,   &next->pick};
    VkDescriptorBufferInfo infos[detail::kStorageBindings];
    VkWriteDescriptorSet writes[detail::kBindingCount];
    for (uint32_t b = 0; b < detail::kStorageBindings; ++b) {
      infos[b] = {bound[b]->handle(), 0, VK_WHOLE_SIZE};
      writes[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      writes[b].dstSet = next->sets[p];
      writes[b].dstBinding = b;
      writes[b].descriptorCount = 1;
      writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[b].pBufferInfo = &infos[b];
    }
    uint32_t written = detail::kStorageBindings;
    const std::pair<uint32_t, const vk::BufferView*> texels[] = {{detail::kSplatTexels, &next->splatTexels},
                                                                 {detail::kOrderTexels, &next->orderTexels},
                                                                 {detail::kGaussianTexels, &next->gaussianTexels},
                                                                 {detail::kWorldTexels, &next->worldTexels},
                                                                 {detail::kShTexels, &next->shTexels}};
    for (auto [binding, view] : texels) {
      if (!*view) continue;  // not read on this path and device
      writes[written] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      writes[written].dstSet = next->sets[p];
      writes[written].dstBinding = binding;
      writes[written].descriptorCount = 1;
      writes[written].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
      writes[written].pTexelBufferView = view->ptr();
      ++written;
    }
    vkUpdateDescriptorSets(context_.device(), written, writes, 0, nullptr);
  }

  pipelines_->useShDegree(context_.device(), static_cast<uint32_t>(cloud.shDegree));
  scene_ = std::move(next);
  count_ = n;
  nodeCount_ = static_cast<int>(nodeColors.size());
  nodes_.assign(kNodeFloats * nodeColors.size(), 0.0f);
  selected_.clear();
  pointed_.clear();
  for (size_t k = 0; k < nodeColors.size(); ++k) {
    float* node = &nodes_[kNodeFloats * k];
    node[3] = 1.0f;  // identity rotation (x, y, z, w)
    for (int c = 0; c < 3; ++c) node[8 + c] = nodeColors[k][c];
  }
  writeNodes();
}

void SplatRenderer::writeNodes() {
  if (!nodes_.empty()) std::memcpy(scene_->nodes.mapped(), nodes_.data(), nodes_.size() * sizeof(float));
  transformsDirty_ = true;
}

void SplatRenderer::setNodeTransforms(const std::vector<Rigid>& transforms) {
  const size_t n = std::min(transforms.size(), static_cast<size_t>(nodeCount_));
  for (size_t k = 0; k < n; ++k) {
    float* node = &nodes_[kNodeFloats * k];
    const Quat& q = transforms[k].q;
    node[0] = static_cast<float>(q.x());
    node[1] = static_cast<float>(q.y());
    node[2] = static_cast<float>(q.z());
    node[3] = static_cast<float>(q.w());
    for (int c = 0; c < 3; ++c) node[4 + c] = static_cast<float>(transforms[k].t[c]);
  }
  writeNodes();
}

void SplatRenderer::setHighlight(const std::vector<bool>& flags) {
  selected_ = flags;
  writeMarks();
}

void SplatRenderer::setPointed(const std::vector<bool>& flags) {
  pointed_ = flags;
  writeMarks();
}

void SplatRenderer::writeMarks() {
  // The shaders' Node colour.w: 1 selected, 0.5 pointed at, 0 neither.
  auto set = [](const std::vector<bool>& f, int k) { return k < static_cast<int>(f.size()) && f[k]; };
  if (!scene_) return;
  for (int k = 0; k < nodeCount_; ++k)
    nodes_[kNodeFloats * k + 11] = set(selected_, k) ? 1.0f : set(pointed_, k) ? 0.5f : 0.0f;
  std::memcpy(scene_->nodes.mapped(), nodes_.data(), nodes_.size() * sizeof(float));
}

void SplatRenderer::recordSort(VkCommandBuffer cmd) {
  if (count_ == 0) return;
  const SceneBuffers& s = *scene_;
  // A CPU device sorts runs of keys serially (radix_serial.comp), a GPU ranks in workgroups.
  const uint32_t groups = cpuStrategies_ ? s.blocks / detail::kSerialWorkgroup : s.blocks;
  const VkPipeline count = cpuStrategies_ ? pipelines_->serialHistogram : pipelines_->histogram;
  const VkPipeline scatter = cpuStrategies_ ? pipelines_->serialScatter : pipelines_->scatter;
  for (uint32_t pass = 0; pass < 4; ++pass) {
    const detail::SortPush push{8 * pass, static_cast<uint32_t>(count_), s.blocks};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines_->layout, 0, 1, &s.sets[pass & 1], 0,
                            nullptr);
    vkCmdPushConstants(cmd, pipelines_->layout, kPushStages, 0, sizeof push, &push);
    for (auto [pipeline, count] :
         {std::pair{count, groups}, std::pair{pipelines_->scan.get(), 1u}, std::pair{scatter, groups}}) {
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
      vkCmdDispatch(cmd, count, 1, 1);
      detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                            VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                            VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
    }
  }
}

void SplatRenderer::stamp(VkCommandBuffer cmd, uint32_t query) const {
  if (timestamps_) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, query);
}

void SplatRenderer::recordTransform(VkCommandBuffer cmd) {
  afterPreviousReads(cmd);
  if (count_ == 0) return;
  const uint32_t push[2] = {static_cast<uint32_t>(count_), static_cast<uint32_t>(nodeCount_)};
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines_->layout, 0, 1, &scene_->sets[0], 0, nullptr);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines_->transform);
  vkCmdPushConstants(cmd, pipelines_->layout, kPushStages, 0, sizeof push, push);
  vkCmdDispatch(cmd, groups(count_, detail::kWorkgroup), 1, 1);
  detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                        VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  transformsDirty_ = false;
}

void SplatRenderer::recordProject(VkCommandBuffer cmd, const Camera& camera, const ViewSettings& settings) {
  afterPreviousReads(cmd);
  vkCmdUpdateBuffer(cmd, scene_->draw.handle(), 0, sizeof kEmptyDraw, kEmptyDraw);
  detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                        VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  if (count_ == 0) return;
  detail::ProjectPush push{};
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) push.worldToCamera[4 * c + r] = static_cast<float>(camera.R(r, c));
    push.worldToCamera[12 + c] = static_cast<float>(camera.t[c]);
  }
  push.worldToCamera[15] = 1.0f;
  push.intrinsics[0] = static_cast<float>(camera.fx);
  push.intrinsics[1] = static_cast<float>(camera.fy);
  push.intrinsics[2] = static_cast<float>(camera.cx);
  push.intrinsics[3] = static_cast<float>(camera.cy);
  const Vec3 eye = camera.position();
  for (int c = 0; c < 3; ++c) push.eye[c] = static_cast<float>(eye[c]);
  push.limits[0] = static_cast<float>(splat::kFrustumClamp * camera.tanHalfFovX());
  push.limits[1] = static_cast<float>(splat::kFrustumClamp * camera.tanHalfFovY());
  push.limits[2] = static_cast<float>(camera.width);
  push.limits[3] = static_cast<float>(camera.height);
  push.counts[0] = static_cast<uint32_t>(count_);
  push.counts[2] = (settings.colorByNode ? detail::kFlagColorByNode : 0u) |
                   (settings.highlight ? detail::kFlagHighlight : 0u) |
                   (path_ == RasterPath::Compute ? detail::kFlagCountTiles : 0u);
  push.counts[3] = static_cast<uint32_t>(nodeCount_);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines_->layout, 0, 1, &scene_->sets[0], 0, nullptr);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines_->project);
  vkCmdPushConstants(cmd, pipelines_->layout, kPushStages, 0, sizeof push, &push);
  vkCmdDispatch(cmd, groups(count_, detail::kWorkgroup), 1, 1);
  detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                        VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
}

void SplatRenderer::recordRaster(VkCommandBuffer cmd, SplatTarget& target) {
  if (path_ == RasterPath::Compute)
    recordTiles(cmd, target);
  else
    recordQuads(cmd, target);
  lastViewport_ = {target.width(), target.height()};
}

void SplatRenderer::recordQuads(VkCommandBuffer cmd, SplatTarget& target) {
  detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                        VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                        VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT,
                        VK_ACCESS_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_SHADER_READ_BIT);
  VkClearValue clear{};
  VkRenderPassBeginInfo rbi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  rbi.renderPass = renderPass_;
  rbi.framebuffer = target.framebuffer();
  rbi.renderArea = {{0, 0}, {static_cast<uint32_t>(target.width()), static_cast<uint32_t>(target.height())}};
  rbi.clearValueCount = 1;
  rbi.pClearValues = &clear;
  vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
  const VkViewport viewport{0, 0, static_cast<float>(target.width()), static_cast<float>(target.height()), 0, 1};
  vkCmdSetViewport(cmd, 0, 1, &viewport);
  vkCmdSetScissor(cmd, 0, 1, &rbi.renderArea);
  const float push[4] = {viewport.width, viewport.height, 0, 0};
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelines_->splat);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelines_->layout, 0, 1, &scene_->sets[0], 0, nullptr);
  vkCmdPushConstants(cmd, pipelines_->layout, kPushStages, 0, sizeof push, push);
  vkCmdDrawIndirect(cmd, scene_->draw.handle(), 0, 1, 16);
  vkCmdEndRenderPass(cmd);
}

void SplatRenderer::record(VkCommandBuffer cmd, SplatTarget& target, const Camera& camera, const ViewSettings& settings,
                           uint32_t view) {
  if (camera.width != target.width() || camera.height != target.height())
    throw VulkanError("camera is " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                      " but the target is " + std::to_string(target.width()) + "x" + std::to_string(target.height()));
  if (view >= kMaxTimedViews)
    throw VulkanError("view " + std::to_string(view) + " of a frame; at most " + std::to_string(kMaxTimedViews));
  const uint32_t base = view * kQueryCount;
  if (timestamps_) vkCmdResetQueryPool(cmd, queries_, base, kQueryCount);
  stamp(cmd, base + kStart);
  if (transformsDirty_) recordTransform(cmd);
  stamp(cmd, base + kTransformed);
  recordProject(cmd, camera, settings);
  stamp(cmd, base + kProjected);
  recordSort(cmd);
  stamp(cmd, base + kSorted);
  recordRaster(cmd, target);
  stamp(cmd, base + kRastered);
  timedViews_[view] = true;
}

Image SplatRenderer::render(const Camera& camera, const ViewSettings& settings) {
  Image image;
  render(camera, settings, image);
  return image;
}

void SplatRenderer::render(const Camera& camera, const ViewSettings& settings, Image& out) {
  if (!offscreen_ || offscreen_->width() != camera.width || offscreen_->height() != camera.height) {
    offscreen_.reset();
    offscreen_ = std::make_unique<SplatTarget>(*this, camera.width, camera.height);
  }
  // A compute-raster frame whose tile lists had to grow, or whose walk had to be cut into
  // more chunks (each at most doubles them, from 32 to 256), is drawn again.
  for (int attempt = 0; attempt < 8; ++attempt) {
    context_.submitAndWait([&](VkCommandBuffer cmd) { record(cmd, *offscreen_, camera, settings); });
    if (path_ != RasterPath::Compute || !fitBins(*offscreen_)) break;
  }
  readBack(*offscreen_, settings.background, out);
}

Image SplatRenderer::readBack(const SplatTarget& target, const Vec3f& background) {
  Image image;
  readBack(target, background, image);
  return image;
}

void SplatRenderer::readBack(const SplatTarget& target, const Vec3f& background, Image& image) {
  const size_t pixels = static_cast<size_t>(target.width()) * target.height();
  if (!readback_ || readback_->size() < 8 * pixels)
    readback_ = std::make_unique<Buffer>(context_, 8 * pixels, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  const Buffer& readback = *readback_;
  context_.submitAndWait([&](VkCommandBuffer cmd) {
    // The raster made its writes visible to transfers.
    detail::imageBarrier(cmd, target.image(), SplatTarget::kLayout, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                         VK_PIPELINE_STAGE_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_ACCESS_TRANSFER_READ_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {static_cast<uint32_t>(target.width()), static_cast<uint32_t>(target.height()), 1};
    vkCmdCopyImageToBuffer(cmd, target.image(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback.handle(), 1, &region);
    // Back to the layout a finished frame leaves, for whoever samples the target next.
    detail::imageBarrier(cmd, target.image(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, SplatTarget::kLayout,
                         VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT,
                         VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_ACCESS_SHADER_READ_BIT);
    detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                          VK_ACCESS_HOST_READ_BIT);
  });

  // Premultiplied colour over the background, as the reference composites it.
  image.width = target.width();
  image.height = target.height();
  image.color.resize(3 * pixels);
  image.alpha.resize(pixels);
  image.depth.clear();
  image.nodeId.clear();
  const auto* half = static_cast<const uint16_t*>(readback.mapped());
  constexpr size_t kBlock = 1024;  // pixels widened at a time, in the cache
  // On two threads: the device is idle by now, and one thread's widening was 1.5 ms of a 720p
  // frame (the whole frame 1.2 ms shorter on two, lavapipe, 30K).
  const size_t blocks = (pixels + kBlock - 1) / kBlock;
  parallelFor(blocks, std::min(2, threadCount(0)), blocks / 2 + 1, [&](size_t b) {
    const size_t first = b * kBlock, n = std::min(kBlock, pixels - first);
    float rgba[4 * kBlock];
    halfValues(half + 4 * first, 4 * n, rgba);
    for (size_t k = 0; k < n; ++k) {
      const size_t p = first + k;
      const float a = rgba[4 * k + 3];
      for (int c = 0; c < 3; ++c) image.color[3 * p + c] = rgba[4 * k + c] + (1.0f - a) * background[c];
      image.alpha[p] = a;
    }
  });
}

PickResult SplatRenderer::pick(int x, int y) {
  if (x < 0 || y < 0 || x >= lastViewport_[0] || y >= lastViewport_[1] || count_ == 0) return {};
  context_.submitAndWait([&](VkCommandBuffer cmd) {
    detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                          VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
    const float push[2] = {x + 0.5f, y + 0.5f};
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines_->pick);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines_->layout, 0, 1, &scene_->sets[0], 0,
                            nullptr);
    vkCmdPushConstants(cmd, pipelines_->layout, kPushStages, 0, sizeof push, push);
    vkCmdDispatch(cmd, 1, 1, 1);
    detail::memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                          VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  });
  const auto* out = static_cast<const float*>(scene_->pick.mapped());
  PickResult result;
  std::memcpy(&result.node, &out[0], sizeof(int));
  result.alpha = out[1];
  result.depth = out[2];
  return result;
}

FrameTimings SplatRenderer::timings(uint32_t view) const {
  FrameTimings t;
  if (!timestamps_ || view >= kMaxTimedViews || !timedViews_[view]) return t;
  uint64_t stamps[kQueryCount];
  if (vkGetQueryPoolResults(context_.device(), queries_, view * kQueryCount, kQueryCount, sizeof stamps, stamps,
                            sizeof(uint64_t), VK_QUERY_RESULT_64_BIT) != VK_SUCCESS)
    return t;
  const double ms = context_.properties().limits.timestampPeriod * 1e-6;
  t.transform = (stamps[kTransformed] - stamps[kStart]) * ms;
  t.project = (stamps[kProjected] - stamps[kTransformed]) * ms;
  t.sort = (stamps[kSorted] - stamps[kProjected]) * ms;
  t.raster = (stamps[kRastered] - stamps[kSorted]) * ms;
  return t;
}

}  // namespace mhg::render
