#include "mhg/splat/image_io.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "mhg/scene/format_error.h"

namespace mhg::splat {

void writePng(const std::string& path, const RenderedImage& image) {
  std::vector<unsigned char> bytes(image.color.size());
  for (size_t i = 0; i < bytes.size(); ++i)
    bytes[i] = static_cast<unsigned char>(std::lround(255.0f * std::clamp(image.color[i], 0.0f, 1.0f)));
  if (!stbi_write_png(path.c_str(), image.width, image.height, 3, bytes.data(), 3 * image.width))
    throw FormatError(path, "cannot write PNG");
}

RenderedImage readPng(const std::string& path) {
  int w = 0, h = 0, channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &channels, 3);
  if (!data) throw FormatError(path, std::string("cannot read PNG: ") + stbi_failure_reason());
  RenderedImage image;
  image.width = w;
  image.height = h;
  image.color.resize(3 * static_cast<size_t>(w) * h);
  for (size_t i = 0; i < image.color.size(); ++i) image.color[i] = data[i] / 255.0f;
  image.alpha.assign(static_cast<size_t>(w) * h, 1.0f);
  stbi_image_free(data);
  return image;
}

double psnr(const RenderedImage& a, const RenderedImage& b) {
  if (a.width != b.width || a.height != b.height || a.color.size() != b.color.size())
    throw std::invalid_argument("psnr: images of different sizes");
  double sum = 0.0;
  for (size_t i = 0; i < a.color.size(); ++i) {
    const double d = std::clamp(a.color[i], 0.0f, 1.0f) - std::clamp(b.color[i], 0.0f, 1.0f);
    sum += d * d;
  }
  const double mse = sum / static_cast<double>(a.color.size());
  return mse > 0.0 ? 10.0 * std::log10(1.0 / mse) : std::numeric_limits<double>::infinity();
}

}  // namespace mhg::splat
