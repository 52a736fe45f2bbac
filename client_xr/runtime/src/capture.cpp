#include "capture.h"

#include <cstdio>

#include "mhg/imaging/png.h"

namespace mhg::xr {

std::string capturePath(const std::string& dir, uint64_t frame, uint32_t view) {
  char name[64];
  std::snprintf(name, sizeof name, "/frame%06llu_view%u.png", static_cast<unsigned long long>(frame), view);
  return dir + name;
}

void writeCapture(const std::string& path, uint32_t width, uint32_t height, const std::vector<uint8_t>& rgb) {
  writePngBytes(path, static_cast<int>(width), static_cast<int>(height), rgb.data());
}

}  // namespace mhg::xr
