#version 450
#extension GL_GOOGLE_include_directive : require
// Compute raster, binning: invocation j walks the j-th of BIN_CHUNKS contiguous chunks of the
// depth-ordered visible splats and visits every tile each one covers. Built twice: counting
// (each invocation owns column j of the tile-major counts, so no atomics) and, with
// TILE_FILL after the counts are scanned into offsets, writing each splat into its tiles'
// lists. A tile's list is its chunks' runs in chunk order, so it is in depth order; after the
// fill, counts[t * BIN_CHUNKS + BIN_CHUNKS - 1] is where tile t's list ends.
#include "common.glsl"

layout(local_size_x = 8) in;  // few invocations in all: small groups spread them over threads
layout(binding = BINDING_SPLAT_TEXELS) uniform samplerBuffer splats;  // four texels per Splat
layout(binding = BINDING_ORDER_TEXELS) uniform usamplerBuffer order;
DRAW_BUFFER
layout(std430, set = 1, binding = BINDING_TILE_COUNTS) buffer Counts { uint counts[]; };
#ifdef TILE_FILL
layout(std430, set = 1, binding = BINDING_TILE_ENTRIES) writeonly buffer Entries { uint entries[]; };
#else
layout(std430, set = 1, binding = BINDING_BIN_INFO) writeonly buffer BinInfo { uint pairs; uint wrapped; } info;
#endif
layout(push_constant) uniform Push { uint tilesX; uint tilesY; uint capacity; } pc;

void main() {
  uint j = gl_GlobalInvocationID.x;
#ifndef TILE_FILL
  if (j == 0u) {  // for the host, which grows the lists for the next frame
    info.pairs = draw.tilePairs;
    info.wrapped = draw.tilePairsWrapped;
  }
#endif
  // Lists that cannot hold the view stay empty: the frame is drawn again once they grow.
  if (draw.tilePairsWrapped != 0u || draw.tilePairs > pc.capacity) return;
  uint visible = draw.vertexCount / QUAD_VERTICES;
  uint chunk = (visible + BIN_CHUNKS - 1u) / BIN_CHUNKS;
  uint begin = min(j * chunk, visible), end = min(begin + chunk, visible);
  for (uint k = begin; k < end; ++k) {
    uint splat = texelFetch(order, int(k)).x;
    uvec4 r = splatTiles(texelFetch(splats, int(4u * splat + 3u)));
    for (uint ty = r.y; ty < r.w; ++ty)
      for (uint tx = r.x; tx < r.z; ++tx) {
        uint slot = (ty * pc.tilesX + tx) * BIN_CHUNKS + j;
#ifdef TILE_FILL
        uint at = counts[slot];
        if (at < pc.capacity) entries[at] = splat;
        counts[slot] = at + 1u;
#else
        counts[slot] += 1u;
#endif
      }
  }
}
