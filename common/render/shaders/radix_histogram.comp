#version 450
#extension GL_GOOGLE_include_directive : require
// Radix sort, step 1 of each 8-bit pass: per-workgroup digit counts, stored digit-major so
// one exclusive scan gives every workgroup its scatter offsets.
#include "common.glsl"

layout(local_size_x = RADIX_WORKGROUP) in;
layout(std430, binding = BINDING_KEYS_IN) readonly buffer Keys { uint keys[]; };
layout(std430, binding = BINDING_HISTOGRAM) writeonly buffer Histogram { uint histogram[]; };
layout(push_constant) uniform Push { uint shift; uint count; uint blocks; } pc;

shared uint counts[256];

void main() {
  uint tid = gl_LocalInvocationID.x, block = gl_WorkGroupID.x;
  counts[tid] = 0u;
  barrier();
  uint base = block * RADIX_BLOCK;
  for (uint k = 0u; k < RADIX_ITEMS; ++k) {
    uint i = base + k * RADIX_WORKGROUP + tid;
    if (i < pc.count) atomicAdd(counts[(keys[i] >> pc.shift) & 255u], 1u);
  }
  barrier();
  histogram[tid * pc.blocks + block] = counts[tid];
}
