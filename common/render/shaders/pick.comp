#version 450
#extension GL_GOOGLE_include_directive : require
// What the reference rasterizer composites at one pixel: the node of the largest weight
// alpha * T, the accumulated alpha and depth. The depth-ordered splats are split into one run
// per thread; a product scan of the runs' transmittances gives each run its starting T, so
// the result, stop rule included, equals the sequential front-to-back loop.
#include "common.glsl"

layout(local_size_x = 256) in;
layout(std430, binding = BINDING_SPLATS) readonly buffer Splats { Splat splats[]; };
layout(std430, binding = BINDING_VALUES_IN) readonly buffer Order { uint order[]; };
DRAW_BUFFER
layout(std430, binding = BINDING_PICK) writeonly buffer Pick { int node; float alpha; float depth; float weight; } result;
layout(push_constant) uniform Push { vec2 pixel; } pc;  // pixel centre

const float MIN_TRANSMITTANCE = 1e-4;
shared float transmittance[256];
shared float bestWeight[256];
shared uint bestIndex[256];
shared float weightSum[256];
shared float depthSum[256];

float alphaAt(Splat s) {
  if (any(lessThan(pc.pixel, s.rect.xy)) || any(greaterThanEqual(pc.pixel, s.rect.zw))) return 0.0;
  vec2 d = s.centerDepth.xy - pc.pixel;
  vec4 co = s.conicOpacity;
  float power = -0.5 * (co.x * d.x * d.x + co.z * d.y * d.y) - co.y * d.x * d.y;
  if (power > 0.0) return 0.0;
  float alpha = min(0.99, co.w * exp(power));
  return alpha < MIN_ALPHA ? 0.0 : alpha;
}

void main() {
  uint tid = gl_LocalInvocationID.x;
  uint count = draw.vertexCount / QUAD_VERTICES;
  uint run = (count + 255u) / 256u;
  uint begin = min(tid * run, count), end = min(begin + run, count);

  float T = 1.0;
  for (uint k = begin; k < end; ++k) T *= 1.0 - alphaAt(splats[order[k]]);
  transmittance[tid] = T;
  barrier();
  for (uint offset = 1u; offset < 256u; offset <<= 1u) {
    float factor = tid >= offset ? transmittance[tid - offset] : 1.0;
    barrier();
    transmittance[tid] *= factor;
    barrier();
  }
  T = tid > 0u ? transmittance[tid - 1u] : 1.0;

  float best = 0.0, wsum = 0.0, dsum = 0.0;
  uint bestK = 0xffffffffu;
  for (uint k = begin; k < end; ++k) {
    Splat s = splats[order[k]];
    float alpha = alphaAt(s);
    if (alpha == 0.0) continue;
    float next = T * (1.0 - alpha);
    if (next < MIN_TRANSMITTANCE) break;
    float w = alpha * T;
    if (w > best) { best = w; bestK = k; }
    wsum += w;
    dsum += w * s.centerDepth.z;
    T = next;
  }
  bestWeight[tid] = best;
  bestIndex[tid] = bestK;
  weightSum[tid] = wsum;
  depthSum[tid] = dsum;
  barrier();
  if (tid == 0u) {
    float b = 0.0, ws = 0.0, ds = 0.0;
    uint bk = 0xffffffffu;
    for (uint t = 0u; t < 256u; ++t) {
      if (bestWeight[t] > b) { b = bestWeight[t]; bk = bestIndex[t]; }
      ws += weightSum[t];
      ds += depthSum[t];
    }
    result.node = bk == 0xffffffffu ? -1 : int(floatBitsToUint(splats[order[bk]].centerDepth.w));
    result.alpha = ws;
    result.depth = ws > 0.0 ? ds / ws : 0.0;
    result.weight = b;
  }
}
