// Swapchains: images made on the application's device, handed out round-robin. Acquire,
// wait and release follow the specification's order (the oldest acquired image is waited
// for, then released); out of order is XR_ERROR_CALL_ORDER_INVALID.
#include <algorithm>

#include "api.h"
#include "two_call.h"
#include "view_config.h"

namespace mhg::xr {
namespace {

constexpr uint32_t kImageCount = 3;

// The formats offered, preferred first: sRGB colour (splat colours are display-referred), then
// linear, then depth.
std::vector<VkFormat> offeredFormats(const VulkanDevice& vk) {
  std::vector<VkFormat> out;
  for (VkFormat f :
       {VK_FORMAT_R8G8B8A8_SRGB, VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_B8G8R8A8_UNORM})
    if (vk.formatSupports(f, VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT | VK_FORMAT_FEATURE_TRANSFER_SRC_BIT))
      out.push_back(f);
  for (VkFormat f : {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D16_UNORM})
    if (vk.formatSupports(f, VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT)) out.push_back(f);
  return out;
}

VkImageUsageFlags vulkanUsage(XrSwapchainUsageFlags u) {
  VkImageUsageFlags v = 0;
  if (u & XR_SWAPCHAIN_USAGE_COLOR_ATTACHMENT_BIT) v |= VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
  if (u & XR_SWAPCHAIN_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT) v |= VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
  if (u & XR_SWAPCHAIN_USAGE_UNORDERED_ACCESS_BIT) v |= VK_IMAGE_USAGE_STORAGE_BIT;
  if (u & XR_SWAPCHAIN_USAGE_TRANSFER_SRC_BIT) v |= VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  if (u & XR_SWAPCHAIN_USAGE_TRANSFER_DST_BIT) v |= VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  if (u & XR_SWAPCHAIN_USAGE_SAMPLED_BIT) v |= VK_IMAGE_USAGE_SAMPLED_BIT;
  return v;
}

}  // namespace

XrResult api::EnumerateSwapchainFormats(XrSession handle, uint32_t capacity, uint32_t* count, int64_t* out) {
  auto lock = lockApi();
  const Session* s = findSession(handle);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  const auto formats = offeredFormats(*s->vk);
  return twoCall(capacity, count, out, uint32_t(formats.size()), [&](int64_t& f, uint32_t i) { f = formats[i]; });
}

XrResult api::CreateSwapchain(XrSession handle, const XrSwapchainCreateInfo* info, XrSwapchain* out) {
  auto lock = lockApi();
  Session* s = findSession(handle);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_SWAPCHAIN_CREATE_INFO) || !out) return XR_ERROR_VALIDATION_FAILURE;
  if (info->createFlags & XR_SWAPCHAIN_CREATE_PROTECTED_CONTENT_BIT) return XR_ERROR_FEATURE_UNSUPPORTED;
  const auto formats = offeredFormats(*s->vk);
  const auto format = static_cast<VkFormat>(info->format);
  if (std::find(formats.begin(), formats.end(), format) == formats.end()) return XR_ERROR_SWAPCHAIN_FORMAT_UNSUPPORTED;
  if (info->width == 0 || info->height == 0 || info->width > kMaxViewSize || info->height > kMaxViewSize ||
      info->arraySize == 0 || info->mipCount == 0)
    return XR_ERROR_VALIDATION_FAILURE;
  if (info->sampleCount != 1 || info->faceCount != 1) return XR_ERROR_FEATURE_UNSUPPORTED;
  if ((info->usageFlags & XR_SWAPCHAIN_USAGE_MUTABLE_FORMAT_BIT) && !findInstance(s->instance)->settings.mutableFormat)
    return XR_ERROR_FEATURE_UNSUPPORTED;
  const bool depth = format == VK_FORMAT_D32_SFLOAT || format == VK_FORMAT_D16_UNORM;
  if ((depth && (info->usageFlags & XR_SWAPCHAIN_USAGE_COLOR_ATTACHMENT_BIT)) ||
      (!depth && (info->usageFlags & XR_SWAPCHAIN_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT)))
    return XR_ERROR_FEATURE_UNSUPPORTED;
  auto sc = std::make_unique<Swapchain>();
  sc->session = handle;
  sc->info = *info;
  sc->info.next = nullptr;
  const uint32_t n = (info->createFlags & XR_SWAPCHAIN_CREATE_STATIC_IMAGE_BIT) ? 1 : kImageCount;
  try {
    // An application that asks for a mutable format may view the images in another format of
    // the same size class (an sRGB image as UNORM, to store display-referred values as they are).
    const VkImageCreateFlags flags =
        (info->usageFlags & XR_SWAPCHAIN_USAGE_MUTABLE_FORMAT_BIT) ? VK_IMAGE_CREATE_MUTABLE_FORMAT_BIT : 0;
    sc->images = std::make_unique<SwapchainImages>(*s->vk, format, flags, vulkanUsage(info->usageFlags), info->width,
                                                   info->height, info->arraySize, info->mipCount, n);
  } catch (const VulkanError& e) {
    logError(std::string("xrCreateSwapchain: ") + e.what());
    return XR_ERROR_RUNTIME_FAILURE;
  }
  *out = runtime().swapchains.add(std::move(sc));
  return XR_SUCCESS;
}

XrResult api::DestroySwapchain(XrSwapchain handle) {
  auto lock = lockApi();
  if (!runtime().swapchains.get(handle)) return XR_ERROR_HANDLE_INVALID;
  runtime().swapchains.erase(handle);
  return XR_SUCCESS;
}

XrResult api::EnumerateSwapchainImages(XrSwapchain handle, uint32_t capacity, uint32_t* count,
                                       XrSwapchainImageBaseHeader* images) {
  auto lock = lockApi();
  const Swapchain* sc = runtime().swapchains.get(handle);
  if (!sc) return XR_ERROR_HANDLE_INVALID;
  auto* vk = reinterpret_cast<XrSwapchainImageVulkan2KHR*>(images);
  if (capacity > 0 && vk)
    for (uint32_t i = 0; i < std::min(capacity, sc->images->count()); ++i)
      if (vk[i].type != XR_TYPE_SWAPCHAIN_IMAGE_VULKAN2_KHR) return XR_ERROR_VALIDATION_FAILURE;
  return twoCall(capacity, count, vk, sc->images->count(),
                 [&](XrSwapchainImageVulkan2KHR& img, uint32_t i) { img.image = sc->images->image(i); });
}

XrResult api::AcquireSwapchainImage(XrSwapchain handle, const XrSwapchainImageAcquireInfo* info, uint32_t* index) {
  auto lock = lockApi();
  Swapchain* sc = runtime().swapchains.get(handle);
  if (!sc) return XR_ERROR_HANDLE_INVALID;
  if ((info && info->type != XR_TYPE_SWAPCHAIN_IMAGE_ACQUIRE_INFO) || !index) return XR_ERROR_VALIDATION_FAILURE;
  const bool isStatic = sc->info.createFlags & XR_SWAPCHAIN_CREATE_STATIC_IMAGE_BIT;
  if (sc->acquired.size() == sc->images->count() || (isStatic && sc->lastReleased >= 0))
    return XR_ERROR_CALL_ORDER_INVALID;
  *index = sc->nextImage;
  sc->acquired.push_back(sc->nextImage);
  sc->nextImage = (sc->nextImage + 1) % sc->images->count();
  return XR_SUCCESS;
}

XrResult api::WaitSwapchainImage(XrSwapchain handle, const XrSwapchainImageWaitInfo* info) {
  auto lock = lockApi();
  Swapchain* sc = runtime().swapchains.get(handle);
  if (!sc) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_SWAPCHAIN_IMAGE_WAIT_INFO)) return XR_ERROR_VALIDATION_FAILURE;
  if (sc->acquired.empty() || sc->waited) return XR_ERROR_CALL_ORDER_INVALID;
  sc->waited = true;  // the runtime never holds an image: it is ready at once
  return XR_SUCCESS;
}

XrResult api::ReleaseSwapchainImage(XrSwapchain handle, const XrSwapchainImageReleaseInfo* info) {
  auto lock = lockApi();
  Swapchain* sc = runtime().swapchains.get(handle);
  if (!sc) return XR_ERROR_HANDLE_INVALID;
  if (info && info->type != XR_TYPE_SWAPCHAIN_IMAGE_RELEASE_INFO) return XR_ERROR_VALIDATION_FAILURE;
  if (!sc->waited) return XR_ERROR_CALL_ORDER_INVALID;
  sc->lastReleased = sc->acquired.front();
  sc->acquired.pop_front();
  sc->waited = false;
  return XR_SUCCESS;
}

}  // namespace mhg::xr
