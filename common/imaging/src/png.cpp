#include "mhg/imaging/png.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cmath>

#include "mhg/scene/format_error.h"

namespace mhg {

void writePng(const std::string& path, const Image& image) {
  std::vector<unsigned char> bytes(image.color.size());
  for (size_t i = 0; i < bytes.size(); ++i)
    bytes[i] = static_cast<unsigned char>(std::lround(255.0f * std::clamp(image.color[i], 0.0f, 1.0f)));
  writePngBytes(path, image.width, image.height, bytes.data());
}

void writePngBytes(const std::string& path, int width, int height, const unsigned char* rgb) {
  if (!stbi_write_png(path.c_str(), width, height, 3, rgb, 3 * width)) throw FormatError(path, "cannot write PNG");
}

Image readPng(const std::string& path) {
  int w = 0, h = 0, channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &channels, 3);
  if (!data) throw FormatError(path, std::string("cannot read PNG: ") + stbi_failure_reason());
  Image image;
  image.width = w;
  image.height = h;
  image.color.resize(3 * static_cast<size_t>(w) * h);
  for (size_t i = 0; i < image.color.size(); ++i) image.color[i] = data[i] / 255.0f;
  image.alpha.assign(static_cast<size_t>(w) * h, 1.0f);
  stbi_image_free(data);
  return image;
}

}  // namespace mhg
