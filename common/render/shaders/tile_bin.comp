#version 450
#extension GL_GOOGLE_include_directive : require
// Compute raster, binning: invocation j walks the j-th of pc.chunks contiguous chunks of the
// visible splats in depth order (splat_gather.comp's copy) and visits every tile each one
// covers. Built twice: counting (each invocation owns column j of the tile-major counts, so no
// atomics) and, with TILE_FILL after the counts are scanned into offsets, writing each splat's
// tile entry into its tiles' lists. A tile's list is its chunks' runs in chunk order, so it is
// in depth order; after the fill, counts[t * chunks + chunks - 1] is where tile t's list ends.
#include "common.glsl"

layout(local_size_x = 8) in;  // few invocations in all: small groups spread them over threads
layout(set = 1, binding = BINDING_SORTED_TEXELS) uniform usamplerBuffer sorted;  // binned splats
DRAW_BUFFER
layout(std430, set = 1, binding = BINDING_TILE_COUNTS) buffer Counts { uint counts[]; };
#ifdef TILE_FILL
layout(std430, set = 1, binding = BINDING_TILE_ENTRIES) writeonly buffer Entries { uvec4 entries[]; };  // ENTRY_TEXELS each
#endif
BIN_INFO_BUFFER
layout(push_constant) uniform Push { uint tilesX; uint tilesY; uint capacity; uint chunks; } pc;

// The k-th splat's tiles, and (filling) its tile entry.
uvec4 visit(uint k, out uvec4 e0, out uvec4 e1) {
  int at = int(BINNED_TEXELS * k);
#ifdef TILE_FILL
  e0 = texelFetch(sorted, at);
  e1 = texelFetch(sorted, at + 1);
#else
  e0 = e1 = uvec4(0u);
#endif
  return texelFetch(sorted, at + 2);
}

void main() {
  uint j = gl_GlobalInvocationID.x;
#ifndef TILE_FILL
  if (j == 0u) {  // for the host, which grows the lists for the next frame
    info.pairs = draw.tilePairs;
    info.wrapped = draw.tilePairsWrapped;
    info.visible = draw.vertexCount / QUAD_VERTICES;
  }
#endif
  // Lists that cannot hold the view stay empty: the frame is drawn again once they grow.
  if (j >= pc.chunks || draw.tilePairsWrapped != 0u || draw.tilePairs > pc.capacity) return;
  uint visible = draw.vertexCount / QUAD_VERTICES;
  uint chunk = (visible + pc.chunks - 1u) / pc.chunks;
  uint k = min(j * chunk, visible), end = min(k + chunk, visible);
  // One loop over the chunk's (splat, tile) pairs, counting its iterations against the loop
  // budget of CPU devices (common.glsl).
  uint x = 0u, y = 0u;
  uvec4 r = uvec4(0u), e0 = uvec4(0u), e1 = uvec4(0u);
  if (k < end) {
    r = visit(k, e0, e1);
    x = r.x;
    y = r.y;
  }
  // The budget in the loop's condition, not in a branch its body would run at every step.
  for (uint steps = 0u; k < end && steps < LOOP_BUDGET; ++steps) {
    uint slot = (y * pc.tilesX + x) * pc.chunks + j;
#ifdef TILE_FILL
    uint at = counts[slot];
    if (at < pc.capacity) {
      entries[ENTRY_TEXELS * at] = e0;
      entries[ENTRY_TEXELS * at + 1u] = e1;
    }
    counts[slot] = at + 1u;
#else
    counts[slot] += 1u;
#endif
    if (++x == r.z) {
      x = r.x;
      if (++y == r.w && ++k < end) {
        r = visit(k, e0, e1);
        x = r.x;
        y = r.y;
      }
    }
  }
  if (k < end) atomicOr(info.truncated, TRUNCATED_WALK);
}
