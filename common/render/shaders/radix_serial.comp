#version 450
#extension GL_GOOGLE_include_directive : require
// Radix sort for CPU devices, steps 1 and 3 of each 8-bit pass (step 2 is radix_scan.comp):
// each of pc.blocks invocations owns a contiguous run of keys and walks it in order, so
// counting needs no atomics and the scatter is stable with no ranking. Built twice, with
// SCATTER for step 3. A CPU device runs a workgroup's invocations as SIMD lanes and reads
// and writes memory lane by lane, so the workgroup ranking of radix_scatter.comp (barriers,
// shared-memory masks) costs it more than it saves; a GPU wants that one.
#include "common.glsl"

layout(local_size_x = SERIAL_WORKGROUP) in;
layout(std430, binding = BINDING_KEYS_IN) readonly buffer KeysIn { uint keysIn[]; };
layout(std430, binding = BINDING_HISTOGRAM) buffer Histogram { uint histogram[]; };  // [digit][run]
#ifdef SCATTER
layout(std430, binding = BINDING_VALUES_IN) readonly buffer ValuesIn { uint valuesIn[]; };
layout(std430, binding = BINDING_KEYS_OUT) writeonly buffer KeysOut { uint keysOut[]; };
layout(std430, binding = BINDING_VALUES_OUT) writeonly buffer ValuesOut { uint valuesOut[]; };
#endif
layout(push_constant) uniform Push { uint shift; uint count; uint blocks; } pc;  // blocks: the runs

void main() {
  uint j = gl_GlobalInvocationID.x;
  uint run = (pc.count + pc.blocks - 1u) / pc.blocks;
  uint begin = min(j * run, pc.count), end = min(begin + run, pc.count);
#ifndef SCATTER
  for (uint d = 0u; d < 256u; ++d) histogram[d * pc.blocks + j] = 0u;
#endif
  for (uint k = begin; k < end; ++k) {
    uint key = keysIn[k];
    uint slot = ((key >> pc.shift) & 255u) * pc.blocks + j;
#ifdef SCATTER
    uint dst = histogram[slot];
    histogram[slot] = dst + 1u;
    keysOut[dst] = key;
    valuesOut[dst] = valuesIn[k];
#else
    histogram[slot] += 1u;
#endif
  }
}
