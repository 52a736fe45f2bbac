#include "shaders.h"

namespace mhg::render::shaders {
namespace {
// Each .inc is glslc -mfmt=c output: a braced list of SPIR-V words.
const uint32_t transformWords[] =
#include "transform.comp.inc"
    ;
const uint32_t projectWords[] =
#include "project.comp.inc"
    ;
const uint32_t radixHistogramWords[] =
#include "radix_histogram.comp.inc"
    ;
const uint32_t radixScanWords[] =
#include "radix_scan.comp.inc"
    ;
const uint32_t radixScatterWords[] =
#include "radix_scatter.comp.inc"
    ;
const uint32_t pickWords[] =
#include "pick.comp.inc"
    ;
const uint32_t tileCountWords[] =
#include "tile_bin.comp.inc"
    ;
const uint32_t tileScanWords[] =
#include "tile_scan.comp.inc"
    ;
const uint32_t tileRunSumsWords[] =
#include "tile_run_sums.comp.inc"
    ;
const uint32_t tileRunOffsetsWords[] =
#include "tile_run_offsets.comp.inc"
    ;
const uint32_t tileFillWords[] =
#include "tile_fill.comp.inc"
    ;
const uint32_t rasterWords[] =
#include "raster.comp.inc"
    ;
const uint32_t serialHistogramWords[] =
#include "radix_serial.comp.inc"
    ;
const uint32_t serialScatterWords[] =
#include "radix_serial_scatter.comp.inc"
    ;
const uint32_t projectTexelsWords[] =
#include "project_texels.comp.inc"
    ;
const uint32_t splatGatherWords[] =
#include "splat_gather.comp.inc"
    ;
const uint32_t projectTexelsSubgroupWords[] =
#include "project_texels_subgroup.comp.inc"
    ;
const uint32_t splatVertWords[] =
#include "splat.vert.inc"
    ;
const uint32_t splatFragWords[] =
#include "splat.frag.inc"
    ;
const uint32_t fullscreenVertWords[] =
#include "fullscreen.vert.inc"
    ;
const uint32_t compositeFragWords[] =
#include "composite.frag.inc"
    ;
}  // namespace

const Code transform{transformWords, sizeof(transformWords)};
const Code project{projectWords, sizeof(projectWords)};
const Code radixHistogram{radixHistogramWords, sizeof(radixHistogramWords)};
const Code radixScan{radixScanWords, sizeof(radixScanWords)};
const Code radixScatter{radixScatterWords, sizeof(radixScatterWords)};
const Code pick{pickWords, sizeof(pickWords)};
const Code tileCount{tileCountWords, sizeof(tileCountWords)};
const Code tileScan{tileScanWords, sizeof(tileScanWords)};
const Code tileRunSums{tileRunSumsWords, sizeof(tileRunSumsWords)};
const Code tileRunOffsets{tileRunOffsetsWords, sizeof(tileRunOffsetsWords)};
const Code tileFill{tileFillWords, sizeof(tileFillWords)};
const Code raster{rasterWords, sizeof(rasterWords)};
const Code serialHistogram{serialHistogramWords, sizeof(serialHistogramWords)};
const Code serialScatter{serialScatterWords, sizeof(serialScatterWords)};
const Code projectTexels{projectTexelsWords, sizeof(projectTexelsWords)};
const Code splatGather{splatGatherWords, sizeof(splatGatherWords)};
const Code projectTexelsSubgroup{projectTexelsSubgroupWords, sizeof(projectTexelsSubgroupWords)};
const Code splatVert{splatVertWords, sizeof(splatVertWords)};
const Code splatFrag{splatFragWords, sizeof(splatFragWords)};
const Code fullscreenVert{fullscreenVertWords, sizeof(fullscreenVertWords)};
const Code compositeFrag{compositeFragWords, sizeof(compositeFragWords)};

}  // namespace mhg::render::shaders
