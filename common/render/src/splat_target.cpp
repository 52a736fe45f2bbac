#include "mhg/render/splat_renderer.h"
#include "tile_bins.h"
#include "vk_check.h"

namespace mhg::render {

SplatTarget::SplatTarget(const SplatRenderer& renderer, int width, int height)
    : device_(renderer.context().device()), width_(width), height_(height) {
  if (width <= 0 || height <= 0) throw VulkanError("render target size must be positive");
  const VulkanContext& context = renderer.context();
  VkImageCreateInfo ici{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ici.imageType = VK_IMAGE_TYPE_2D;
  ici.format = kFormat;
  ici.extent = {static_cast<uint32_t>(width), static_cast<uint32_t>(height), 1};
  ici.mipLevels = 1;
  ici.arrayLayers = 1;
  ici.samples = VK_SAMPLE_COUNT_1_BIT;
  ici.tiling = VK_IMAGE_TILING_OPTIMAL;
  ici.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  if (renderer.rasterPath() == RasterPath::Compute) ici.usage |= VK_IMAGE_USAGE_STORAGE_BIT;
  ici.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  MHG_VK(vkCreateImage(device_, &ici, nullptr, image_.replace(device_)));
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device_, image_, &req);
  VkMemoryAllocateInfo mai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  mai.allocationSize = req.size;
  mai.memoryTypeIndex = context.memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  MHG_VK(vkAllocateMemory(device_, &mai, nullptr, memory_.replace(device_)));
  MHG_VK(vkBindImageMemory(device_, image_, memory_, 0));
  VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vci.image = image_;
  vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vci.format = kFormat;
  vci.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  MHG_VK(vkCreateImageView(device_, &vci, nullptr, view_.replace(device_)));
  VkFramebufferCreateInfo fci{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fci.renderPass = renderer.renderPass();
  fci.attachmentCount = 1;
  fci.pAttachments = view_.ptr();
  fci.width = static_cast<uint32_t>(width);
  fci.height = static_cast<uint32_t>(height);
  fci.layers = 1;
  MHG_VK(vkCreateFramebuffer(device_, &fci, nullptr, framebuffer_.replace(device_)));
}

SplatTarget::~SplatTarget() = default;

}  // namespace mhg::render
