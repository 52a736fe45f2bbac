#version 450
#extension GL_GOOGLE_include_directive : require
// Radix sort, step 3: stable scatter. Each round of 256 keys ranks a key among the earlier
// keys of the round with the same digit through a 256-bit mask per digit (no subgroup
// operations, so it is independent of the device's subgroup size).
#include "common.glsl"

layout(local_size_x = RADIX_WORKGROUP) in;
layout(std430, binding = BINDING_KEYS_IN) readonly buffer KeysIn { uint keysIn[]; };
layout(std430, binding = BINDING_VALUES_IN) readonly buffer ValuesIn { uint valuesIn[]; };
layout(std430, binding = BINDING_KEYS_OUT) writeonly buffer KeysOut { uint keysOut[]; };
layout(std430, binding = BINDING_VALUES_OUT) writeonly buffer ValuesOut { uint valuesOut[]; };
layout(std430, binding = BINDING_HISTOGRAM) readonly buffer Histogram { uint histogram[]; };
layout(push_constant) uniform Push { uint shift; uint count; uint blocks; } pc;

const uint WORDS = RADIX_WORKGROUP / 32u;
shared uint offsets[256];
shared uint masks[256 * WORDS];

void main() {
  uint tid = gl_LocalInvocationID.x, block = gl_WorkGroupID.x;
  offsets[tid] = histogram[tid * pc.blocks + block];
  uint word = tid / 32u, bit = 1u << (tid % 32u);
  for (uint k = 0u; k < RADIX_ITEMS; ++k) {
    for (uint w = 0u; w < WORDS; ++w) masks[tid * WORDS + w] = 0u;
    barrier();
    uint i = block * RADIX_BLOCK + k * RADIX_WORKGROUP + tid;
    bool valid = i < pc.count;
    uint key = valid ? keysIn[i] : 0u;
    uint digit = (key >> pc.shift) & 255u;
    if (valid) atomicOr(masks[digit * WORDS + word], bit);
    barrier();
    if (valid) {
      uint rank = bitCount(masks[digit * WORDS + word] & (bit - 1u));
      for (uint w = 0u; w < word; ++w) rank += bitCount(masks[digit * WORDS + w]);
      uint dst = offsets[digit] + rank;
      keysOut[dst] = key;
      valuesOut[dst] = valuesIn[i];
    }
    barrier();
    uint total = 0u;
    for (uint w = 0u; w < WORDS; ++w) total += bitCount(masks[tid * WORDS + w]);
    offsets[tid] += total;
    barrier();
  }
}
