#version 450
#extension GL_GOOGLE_include_directive : require
// Compute raster, blending: RASTER_TILES_PER_GROUP square tiles of RASTER_TILE pixels a
// workgroup, each invocation a column of a tile, so one splat read from the tile's depth-ordered
// list serves RASTER_TILE pixels (reads, not arithmetic, bound a CPU device: lavapipe gathers
// every read lane by lane, so the lists are read as texels, in order, each entry holding what
// the blending needs of its splat). Each pixel composites front to back as the reference does
// (0.99 alpha clamp, 1/255 skip, stop before transmittance falls under 1e-4); an invocation
// stops once its pixels all have. Writes premultiplied colour and alpha, as the graphics
// path's "under" blend does.
#include "common.glsl"

#define ROWS RASTER_TILE
layout(local_size_x = RASTER_TILE * RASTER_TILES_PER_GROUP) in;
layout(set = 1, binding = BINDING_TARGET, rgba16f) uniform writeonly image2D target;
layout(std430, set = 1, binding = BINDING_TILE_COUNTS) readonly buffer Counts { uint counts[]; };
layout(set = 1, binding = BINDING_ENTRY_TEXELS) uniform usamplerBuffer entries;  // ENTRY_TEXELS each
BIN_INFO_BUFFER
layout(push_constant) uniform Push { uint tilesX; uint tilesY; uint capacity; uint chunks; } pc;

const float MIN_TRANSMITTANCE = 1e-4;

uint listEnd(uint tile) { return min(counts[tile * pc.chunks + pc.chunks - 1u], pc.capacity); }

void main() {
  uint tx = gl_WorkGroupID.x * RASTER_TILES_PER_GROUP + gl_LocalInvocationID.x / RASTER_TILE;
  uint tile = gl_WorkGroupID.y * pc.tilesX + tx;
  uint begin = 0u, end = 0u;  // a workgroup past the last column of tiles draws nothing
  if (tx < pc.tilesX) {
    begin = tile == 0u ? 0u : listEnd(tile - 1u);
    end = listEnd(tile);
  }
  if (end - begin > LOOP_BUDGET && gl_LocalInvocationIndex % RASTER_TILE == 0u) atomicOr(info.truncated, TRUNCATED_LIST);
  ivec2 size = imageSize(target);
  ivec2 first = ivec2(gl_WorkGroupID.xy * uvec2(RASTER_TILES_PER_GROUP * RASTER_TILE, RASTER_TILE)) +
                ivec2(gl_LocalInvocationID.x, 0);
  vec2 centre = vec2(first) + 0.5;
  float T[ROWS];
  vec3 C[ROWS];
  uint live = 0u;  // rows still compositing
  for (uint r = 0u; r < ROWS; ++r) {
    T[r] = 1.0;
    C[r] = vec3(0.0);
    if (first.x < size.x && first.y + int(r) < size.y) live |= 1u << r;
  }
  for (uint k = begin; k < end && live != 0u; ++k) {
    int at = int(ENTRY_TEXELS * k);
    vec2 center;
    vec4 co;
    vec3 color;
    unpackTileEntry(texelFetch(entries, at), texelFetch(entries, at + 1), center, co, color);
    vec2 d0 = center - centre;
    // power at d = (d0.x, d0.y - r) is a quadratic in r: stepped by its differences.
    float power = -0.5 * (co.x * d0.x * d0.x + co.z * d0.y * d0.y) - co.y * d0.x * d0.y;
    float step = co.z * (d0.y - 0.5) + co.y * d0.x;
    for (uint r = 0u; r < ROWS; ++r) {
      float alpha = min(0.99, co.w * exp(power));
      float next = T[r] * (1.0 - alpha);
      // Selects, not branches: a CPU device runs both sides of a branch under masks anyway.
      bool hit = (live & (1u << r)) != 0u && power <= 0.0 && alpha >= MIN_ALPHA;
      bool done = hit && next < MIN_TRANSMITTANCE;
      bool take = hit && !done;
      live &= ~(uint(done) << r);
      C[r] += (take ? alpha * T[r] : 0.0) * color;
      T[r] = take ? next : T[r];
      power += step;
      step -= co.z;
    }
  }
  for (uint r = 0u; r < ROWS; ++r)
    if (first.x < size.x && first.y + int(r) < size.y) imageStore(target, first + ivec2(0, r), vec4(C[r], 1.0 - T[r]));
}
