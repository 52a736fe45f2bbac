#pragma once
// The Vulkan splat renderer both clients share. Per frame, on the GPU: move every Gaussian by
// its node's streamed transform (a node-transform buffer indexed by node_id), project it as the
// INRIA rasterizer does, radix-sort by depth, and blend front to back, so the image matches the
// CPU reference (common/splat). Two raster paths: quads through the graphics pipeline, or in
// compute as the tile rasterizers do (bin the depth-ordered splats into 16x16 tiles, blend each
// tile in one workgroup with early termination). Colour-by-node, highlight of a node set, and a
// pick pass that returns what the reference composites at one pixel.
#include <vulkan/vulkan.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mhg/imaging/camera.h"
#include "mhg/math/rigid.h"
#include "mhg/render/context.h"
#include "mhg/render/vk_handle.h"
#include "mhg/scene/gaussian_cloud.h"
#include "mhg/splat/rasterizer.h"

namespace mhg::render {
namespace detail {
struct SplatPipelines;
struct TileBins;
class Buffer;
}  // namespace detail

// How splats are blended into the target. Graphics: one quad per splat through the graphics
// pipeline's blending (fast where triangle setup is hardware). Compute: tile lists blended in
// compute workgroups, which stop once every pixel of a tile is opaque (fast on CPU devices,
// where triangle setup is software). Auto: compute on CPU devices, graphics on GPUs.
enum class RasterPath { Auto, Graphics, Compute };
const char* rasterPathName(RasterPath path);
std::optional<RasterPath> parseRasterPath(const std::string& name);  // "auto", "graphics", "compute"
// The clients' --raster flag: its help, and the check that names what is wrong.
constexpr const char* kRasterPathHelp =
    "splat raster: auto (compute on CPU devices, graphics on GPUs), compute, graphics";
std::string rasterPathProblem(const std::string& name);  // empty when `name` is a path

struct ViewSettings {
  Vec3f background = Vec3f::Zero();
  bool colorByNode = false;
  bool highlight = true;  // tint the nodes set by setHighlight and setPointed
};

// GPU time of the last recorded frame's stages, in milliseconds (0 for a stage it skipped).
struct FrameTimings {
  double transform = 0, project = 0, sort = 0, raster = 0;
  double total() const { return transform + project + sort + raster; }
};

struct PickResult {
  int node = -1;    // node of the largest contribution at the pixel, -1 where empty
  float alpha = 0;  // accumulated opacity there
  float depth = 0;  // alpha-weighted view depth (0 where empty)
};

class SplatRenderer;

// An offscreen colour image (RGBA16F, premultiplied, background composited) the renderer draws
// into; after a frame it is ready to be sampled (e.g. composited into a window) or read back.
class SplatTarget {
 public:
  SplatTarget(const SplatRenderer& renderer, int width, int height);
  ~SplatTarget();
  SplatTarget(const SplatTarget&) = delete;
  SplatTarget& operator=(const SplatTarget&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  VkImage image() const { return image_; }
  VkImageView view() const { return view_; }
  VkFramebuffer framebuffer() const { return framebuffer_; }
  static constexpr VkFormat kFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
  // Layout the image is left in after a frame.
  static constexpr VkImageLayout kLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;

 private:
  friend class SplatRenderer;

  VkDevice device_;
  int width_, height_;
  // Destroyed in reverse: the bins (whose descriptors name the view), framebuffer, view,
  // image, then its memory.
  vk::Memory memory_;
  vk::Image image_;
  vk::ImageView view_;
  vk::Framebuffer framebuffer_;
  std::unique_ptr<detail::TileBins> bins_;  // the compute raster's, made by its first frame here
};

class SplatRenderer {
 public:
  // Throws VulkanError when `path` is Compute and the device cannot write the target format
  // from compute shaders.
  explicit SplatRenderer(VulkanContext& context, RasterPath path = RasterPath::Auto);
  ~SplatRenderer();
  SplatRenderer(const SplatRenderer&) = delete;
  SplatRenderer& operator=(const SplatRenderer&) = delete;

  // Uploads the canonical Gaussians, with one display colour per node (colour-by-node). Node
  // transforms reset to identity. Throws VulkanError naming the limit when the scene does not
  // fit the device (storage-buffer range, dispatch size).
  void setScene(const GaussianCloud& cloud, const std::vector<Vec3f>& nodeColors);
  // The streamed global transforms, one per node (x -> R x + t); extra entries are ignored,
  // missing ones stay as they were. Call between frames, not while one is in flight.
  void setNodeTransforms(const std::vector<Rigid>& transforms);
  // Which nodes to tint (one flag per node): the selection (orange), and what a pointer is
  // on (lighter; the selection's tint wins where both are set). Empty clears either.
  void setHighlight(const std::vector<bool>& nodes);
  void setPointed(const std::vector<bool>& nodes);

  // Views of one frame whose timings are kept apart (a headset's two eyes, and room to spare).
  static constexpr uint32_t kMaxTimedViews = 4;

  // Records one view of `camera` into `target` (sized like the camera). Node transforms are
  // applied once after they change, so several views of one frame (stereo) share that pass;
  // `view` (< kMaxTimedViews) says which view of the frame it is, for timings(). A target is
  // drawn at most once per command buffer. On the compute path a target's tile lists grow
  // when its last frame needed more (that frame lost the splats that did not fit; render()
  // draws such a frame again); a view that would need more than the device's largest buffer
  // throws VulkanError naming the limit.
  void record(VkCommandBuffer cmd, SplatTarget& target, const Camera& camera, const ViewSettings& settings,
              uint32_t view = 0);
  // The stages record() runs, for benchmarks and for clients that draw several views of one
  // frame: node transforms (once per frame), then per view projection, depth sort, raster
  // (on the compute path: binning into tiles and blending).
  void recordTransform(VkCommandBuffer cmd);
  void recordProject(VkCommandBuffer cmd, const Camera& camera, const ViewSettings& settings);
  void recordSort(VkCommandBuffer cmd);
  void recordRaster(VkCommandBuffer cmd, SplatTarget& target);
  // Headless: renders into an internal target, waits, and reads the image back. The overloads
  // taking `out` reuse its storage (a client drawing frame after frame keeps one image).
  Image render(const Camera& camera, const ViewSettings& settings);
  void render(const Camera& camera, const ViewSettings& settings, Image& out);
  // A finished frame of `target` on the host, composited over `background` (waits).
  Image readBack(const SplatTarget& target, const Vec3f& background);
  void readBack(const SplatTarget& target, const Vec3f& background, Image& out);
  // The last recorded frame at pixel (x, y); waits for the device.
  PickResult pick(int x, int y);
  // Timings of view `view` of the last completed frame (needs timestamp support; zeros
  // otherwise, and for a view not recorded). The transform pass counts in the view that ran it.
  FrameTimings timings(uint32_t view = 0) const;

  size_t gaussianCount() const { return count_; }
  int nodeCount() const { return nodeCount_; }
  VulkanContext& context() const { return context_; }
  VkRenderPass renderPass() const { return renderPass_; }
  RasterPath rasterPath() const { return path_; }  // Graphics or Compute, never Auto

 private:
  struct SceneBuffers;
  void recordQuads(VkCommandBuffer cmd, SplatTarget& target);
  void recordTiles(VkCommandBuffer cmd, SplatTarget& target);
  // The compute raster's buffers of `target`, made or grown to what its last frame needed;
  // true when they grew (that frame lost splats).
  bool fitBins(SplatTarget& target);
  void writeNodes();
  void writeMarks();
  void stamp(VkCommandBuffer cmd, uint32_t query) const;

  VulkanContext& context_;
  RasterPath path_;
  vk::RenderPass renderPass_;  // first in, last out: the pipelines and targets use it
  std::unique_ptr<detail::SplatPipelines> pipelines_;
  std::unique_ptr<SceneBuffers> scene_;
  std::unique_ptr<SplatTarget> offscreen_;
  std::unique_ptr<detail::Buffer> readback_;
  vk::QueryPool queries_;
  size_t count_ = 0;
  int nodeCount_ = 0;
  std::vector<float> nodes_;  // 12 floats per node, as the shaders' Node
  std::vector<bool> selected_, pointed_;
  bool transformsDirty_ = true;
  bool cpuDevice_ = false;      // a CPU device: its loop limit is checked
  bool cpuStrategies_ = false;  // serial-run sort (radix_serial.comp), texel reads in projection
  bool timestamps_ = false;
  std::array<int, 2> lastViewport_{};
  std::array<bool, kMaxTimedViews> timedViews_{};
};

}  // namespace mhg::render
