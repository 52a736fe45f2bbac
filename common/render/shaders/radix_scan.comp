#version 450
#extension GL_GOOGLE_include_directive : require
// Radix sort, step 2: exclusive prefix sum over the whole digit-major histogram, in one
// workgroup (each thread scans a contiguous run, then the runs' totals are scanned). Built a
// second time with TILE_SCAN for the run sums of the compute raster's per-(tile, chunk)
// counts (tile_runs.comp).
#include "common.glsl"

layout(local_size_x = RADIX_WORKGROUP) in;
#ifdef TILE_SCAN
layout(std430, set = 1, binding = BINDING_TILE_COUNTS) buffer Histogram { uint histogram[]; };
#else
layout(std430, binding = BINDING_HISTOGRAM) buffer Histogram { uint histogram[]; };
#endif
#ifdef TILE_SCAN
layout(push_constant) uniform Push { uint count; uint sumsAt; uint runs; } pc;  // histogram[sumsAt, + runs)
#else
layout(push_constant) uniform Push { uint shift; uint count; uint blocks; } pc;
#endif

shared uint totals[RADIX_WORKGROUP];

void main() {
  uint tid = gl_LocalInvocationID.x;
#ifdef TILE_SCAN
  uint base = pc.sumsAt, size = pc.runs;
#else
  uint base = 0u, size = 256u * pc.blocks;
#endif
  uint run = (size + RADIX_WORKGROUP - 1u) / RADIX_WORKGROUP;
  uint begin = min(tid * run, size), end = min(begin + run, size);
  uint sum = 0u;
  for (uint i = begin; i < end; ++i) sum += histogram[base + i];
  totals[tid] = sum;
  barrier();
  for (uint offset = 1u; offset < RADIX_WORKGROUP; offset <<= 1u) {
    uint add = tid >= offset ? totals[tid - offset] : 0u;
    barrier();
    totals[tid] += add;
    barrier();
  }
  uint running = totals[tid] - sum;
  for (uint i = begin; i < end; ++i) {
    uint c = histogram[base + i];
    histogram[base + i] = running;
    running += c;
  }
}
