#pragma once
// INRIA 3DGS PLY reading and writing (binary little-endian or ASCII), with our optional
// integer node_id property. Unknown properties and elements are skipped.
#include <string>

#include "mhg/scene/gaussian_cloud.h"

namespace mhg {

enum class PlyEncoding { BinaryLittleEndian, Ascii };

// Throws FormatError naming the file and the problem (truncated data, missing properties,
// non-finite values, an SH layout of no degree, negative node ids...).
GaussianCloud readPly(const std::string& path);

// Writes atomically (a temporary file renamed into place), so a failed write never
// destroys an existing file. Throws FormatError on I/O failure.
void writePly(const std::string& path, const GaussianCloud& cloud,
              PlyEncoding encoding = PlyEncoding::BinaryLittleEndian, bool withNodeIds = true);

}  // namespace mhg
