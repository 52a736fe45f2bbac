#pragma once
#include <string>

#include "mhg/splat/rasterizer.h"

namespace mhg::splat {

// Writes the colour (clamped to [0, 1], 8 bits) as a PNG. Throws FormatError on failure.
void writePng(const std::string& path, const RenderedImage& image);
// Reads an 8-bit PNG as colour in [0, 1] (alpha 1). Throws FormatError on failure.
RenderedImage readPng(const std::string& path);
// Peak signal-to-noise ratio of two images' colours (values in [0, 1]), in dB.
double psnr(const RenderedImage& a, const RenderedImage& b);

}  // namespace mhg::splat
