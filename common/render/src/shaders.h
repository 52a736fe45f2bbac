#pragma once
// SPIR-V of the shaders in ../shaders, compiled by glslc at build time and embedded.
#include <cstddef>
#include <cstdint>

namespace mhg::render::shaders {

struct Code {
  const uint32_t* words;
  size_t bytes;
};

extern const Code transform, project, radixHistogram, radixScan, radixScatter, pick;
extern const Code tileCount, tileRunSums, tileScan, tileRunOffsets, tileFill, raster, serialHistogram, serialScatter,
    projectTexels, projectTexelsSubgroup, splatGather;
extern const Code splatVert, splatFrag, fullscreenVert, compositeFrag;

}  // namespace mhg::render::shaders
