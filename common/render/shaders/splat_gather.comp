#version 450
#extension GL_GOOGLE_include_directive : require
// Compute raster: the visible splats copied into depth order as binned splats (common.glsl), so
// the binning walk (which passes over them twice) reads them in order. Read at random, each
// splat is a stall for a CPU device's walk, which waits on every lane; here the eight lanes'
// reads overlap.
#include "common.glsl"

layout(local_size_x = 64) in;
layout(binding = BINDING_SPLAT_TEXELS) uniform samplerBuffer splats;  // four texels per Splat
layout(binding = BINDING_ORDER_TEXELS) uniform usamplerBuffer order;
DRAW_BUFFER
layout(std430, set = 1, binding = BINDING_SORTED_SPLATS) writeonly buffer Sorted { uvec4 sorted[]; };  // binned splats

void main() {
  uint k = gl_GlobalInvocationID.x;
  if (k >= draw.vertexCount / QUAD_VERTICES) return;
  int at = 4 * int(texelFetch(order, int(k)).x);
  uvec4 e0, e1;
  packTileEntry(texelFetch(splats, at), texelFetch(splats, at + 1), texelFetch(splats, at + 2), e0, e1);
  sorted[BINNED_TEXELS * k] = e0;
  sorted[BINNED_TEXELS * k + 1u] = e1;
  sorted[BINNED_TEXELS * k + 2u] = splatTiles(texelFetch(splats, at + 3));
}
