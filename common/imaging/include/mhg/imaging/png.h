#pragma once
#include <string>

#include "mhg/imaging/image.h"

namespace mhg {

// Writes the colour (clamped to [0, 1], 8 bits) as a PNG. Throws FormatError on failure.
void writePng(const std::string& path, const Image& image);
// Writes 8-bit RGB rows (top first) as they are. Throws FormatError on failure.
void writePngBytes(const std::string& path, int width, int height, const unsigned char* rgb);
// Reads an 8-bit PNG as colour in [0, 1] (alpha 1). Throws FormatError on failure.
Image readPng(const std::string& path);

}  // namespace mhg
