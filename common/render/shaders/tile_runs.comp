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
layout(push_constant) uniform Push { uint count; uint sumsAt; } pc;  // sumsAt: count in whole runs

void main() {
  uint run = gl_GlobalInvocationID.x;
  uint begin = min(run * SCAN_RUN, pc.count), end = min(begin + SCAN_RUN, pc.count);
  if (begin >= end) return;
#ifdef RUN_SUMS
  uint sum = 0u;
  for (uint i = begin; i < end; ++i) sum += counts[i];
  counts[pc.sumsAt + run] = sum;
#else
  uint running = counts[pc.sumsAt + run];
  for (uint i = begin; i < end; ++i) {
    uint c = counts[i];
    counts[i] = running;
    running += c;
  }
#endif
}
