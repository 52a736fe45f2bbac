#pragma once
#include <vulkan/vulkan.h>

namespace mhg::render::detail {

const char* resultName(VkResult result);
// Throws VulkanError "<what> failed: VK_ERROR_..." unless result is VK_SUCCESS.
void check(VkResult result, const char* what);

}  // namespace mhg::render::detail

#define MHG_VK(call) ::mhg::render::detail::check((call), #call)
