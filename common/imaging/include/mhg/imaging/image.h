#pragma once
// An RGB image with coverage, as renderers produce it and datasets hold it; optional depth
// and node-id planes for picking. Colours are linear floats, row-major.
#include <cstdint>
#include <vector>

#include "mhg/math/types.h"

namespace mhg {

struct Image {
  int width = 0, height = 0;
  std::vector<float> color;     // r, g, b per pixel, row-major, background composited
  std::vector<float> alpha;     // coverage: 1 - final transmittance (1 for a photo)
  std::vector<float> depth;     // alpha-weighted view depth / alpha (0 where empty), when asked
  std::vector<int32_t> nodeId;  // node of the largest contribution, -1 where empty, when asked

  Vec3f pixel(int x, int y) const {
    const size_t i = 3 * (static_cast<size_t>(y) * width + x);
    return {color[i], color[i + 1], color[i + 2]};
  }
};

// Peak signal-to-noise ratio of two images' colours (values clamped to [0, 1]), in dB;
// throws std::invalid_argument when their sizes differ.
double psnr(const Image& a, const Image& b);

}  // namespace mhg
