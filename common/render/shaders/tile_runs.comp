#version 450
#extension GL_GOOGLE_include_directive : require
// Compute raster, the scan of the binning's per-(tile, chunk) counts, spread over workgroups
// (one workgroup is one CPU thread's serial work on a CPU device: 4 ms at 340K, 720p), in runs
// of SCAN_RUN counts, one invocation each. Built twice: with RUN_SUMS each run's total goes
// into the run sums after the counts (counts[sumsAt + run]); radix_scan.comp as TILE_SCAN
// then scans the run sums in one workgroup; without RUN_SUMS each run is scanned from its
// run's offset, which leaves the exclusive prefix sum of all the counts.
#include "common.glsl"

layout(local_size_x = RADIX_WORKGROUP) in;
layout(std430, set = 1, binding = BINDING_TILE_COUNTS) buffer Counts { uint counts[]; };
// The same counts four at a time: a CPU device reads and writes a storage buffer lane by lane,
// so a quarter of the accesses (the counts come in whole multiples of four: chunks are).
layout(std430, set = 1, binding = BINDING_TILE_COUNTS) buffer Counts4 { uvec4 counts4[]; };
layout(push_constant) uniform Push { uint count; uint sumsAt; } pc;  // sumsAt: count in whole runs

void main() {
  uint run = gl_GlobalInvocationID.x;
  uint begin = min(run * SCAN_RUN, pc.count), end = min(begin + SCAN_RUN, pc.count);
  if (begin >= end) return;
#ifdef RUN_SUMS
  uvec4 sum = uvec4(0u);
  for (uint i = begin / 4u; i < end / 4u; ++i) sum += counts4[i];
  counts[pc.sumsAt + run] = sum.x + sum.y + sum.z + sum.w;
#else
  uint running = counts[pc.sumsAt + run];
  for (uint i = begin / 4u; i < end / 4u; ++i) {
    uvec4 c = counts4[i];
    uvec4 offsets = running + uvec4(0u, c.x, c.x + c.y, c.x + c.y + c.z);
    counts4[i] = offsets;
    running = offsets.w + c.w;
  }
#endif
}
