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
// The same keys (and values) four at a time: a CPU device reads a storage buffer lane by lane,
// so a quarter of the reads. Runs are whole multiples of four keys; the last one's remainder
// is read one at a time.
layout(std430, binding = BINDING_KEYS_IN) readonly buffer KeysIn4 { uvec4 keysIn4[]; };
layout(std430, binding = BINDING_HISTOGRAM) buffer Histogram { uint histogram[]; };  // [digit][run]
#ifdef SCATTER
layout(std430, binding = BINDING_VALUES_IN) readonly buffer ValuesIn { uint valuesIn[]; };
layout(std430, binding = BINDING_VALUES_IN) readonly buffer ValuesIn4 { uvec4 valuesIn4[]; };
layout(std430, binding = BINDING_KEYS_OUT) writeonly buffer KeysOut { uint keysOut[]; };
layout(std430, binding = BINDING_VALUES_OUT) writeonly buffer ValuesOut { uint valuesOut[]; };
#endif
layout(push_constant) uniform Push { uint shift; uint count; uint blocks; } pc;  // blocks: the runs

// The next key of run j, in order.
void visit(uint j, uint key, uint value) {
  uint slot = ((key >> pc.shift) & 255u) * pc.blocks + j;
#ifdef SCATTER
  uint dst = histogram[slot];
  histogram[slot] = dst + 1u;
  keysOut[dst] = key;
  valuesOut[dst] = value;
#else
  histogram[slot] += 1u;
#endif
}

void main() {
  uint j = gl_GlobalInvocationID.x;
  uint run = ((pc.count + pc.blocks - 1u) / pc.blocks + 3u) & ~3u;
  uint begin = min(j * run, pc.count), end = min(begin + run, pc.count);
  uint whole = begin + ((end - begin) & ~3u);  // the end of the run's whole quads of keys
#ifndef SCATTER
  for (uint d = 0u; d < 256u; ++d) histogram[d * pc.blocks + j] = 0u;
#endif
  for (uint q = begin / 4u; q < whole / 4u; ++q) {
    uvec4 keys = keysIn4[q];
#ifdef SCATTER
    uvec4 values = valuesIn4[q];
#else
    uvec4 values = uvec4(0u);
#endif
    for (uint i = 0u; i < 4u; ++i) visit(j, keys[i], values[i]);
  }
  for (uint k = whole; k < end; ++k) {
#ifdef SCATTER
    visit(j, keysIn[k], valuesIn[k]);
#else
    visit(j, keysIn[k], 0u);
#endif
  }
}
