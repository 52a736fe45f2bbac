#pragma once
// Saves submitted eye images: MHG_XR_CAPTURE_DIR/frame%06d_view%d.png, RGB, the bytes as the
// swapchain stores them.
#include <cstdint>
#include <string>
#include <vector>

namespace mhg::xr {

std::string capturePath(const std::string& dir, uint64_t frame, uint32_t view);
// Throws on failure (naming the file).
void writeCapture(const std::string& path, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgb);

}  // namespace mhg::xr
