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
#define ANCHOR 4u  // the row whose exponential is taken anew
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
  // Transmittance per row; a pixel that has stopped keeps the last one negated, so the
  // blending below needs no mask of live pixels (a stopped pixel's next is never taken).
  float T[ROWS];
  vec3 C[ROWS];
  for (uint r = 0u; r < ROWS; ++r) {
    T[r] = first.x < size.x && first.y + int(r) < size.y ? 1.0 : 0.0;
    C[r] = vec3(0.0);
  }
  bool live = true;
  for (uint k = begin; k < end && live; ++k) {
    int at = int(ENTRY_TEXELS * k);
    vec2 center;
    vec4 co;
    vec3 color;
    unpackTileEntry(texelFetch(entries, at), texelFetch(entries, at + 1), center, co, color);
    vec2 d0 = center - centre;
    // power at d = (d0.x, d0.y - r) is a quadratic in r: power(r + 1) = power(r) + step(r),
    // step(r + 1) = step(r) - co.z. Its exponential follows by products, exp(step) by
    // exp(-co.z), anchored anew at row ANCHOR: four exps a column instead of one a pixel. A
    // product cannot lose a pixel the splat reaches: with the projection's low-pass (conic
    // at most 1 / LOW_PASS) power rises at most 34 in three rows where it ends above
    // log(1/255), so an anchor that underflows (power < -87) is followed only by misses.
    // step is clamped so that exp(step) stays finite; it exceeds 80 only where power is
    // below -900 (both sides zero).
    float power = -0.5 * (co.x * d0.x * d0.x + co.z * d0.y * d0.y) - co.y * d0.x * d0.y;
    float step = co.z * (d0.y - 0.5) + co.y * d0.x;
    float e = exp(power);
    float ratio = exp(min(step, 80.0));
    float shrink = exp(-co.z);
    float anchor = exp(power + float(ANCHOR) * step - float(ANCHOR * (ANCHOR - 1u) / 2u) * co.z);
    float most = 0.0;
    for (uint r = 0u; r < ROWS; ++r) {
      if (r == ANCHOR) e = anchor;
      float alpha = min(0.99, co.w * e);
      float a = alpha * T[r];
      float next = T[r] - a;
      // Selects, not branches: a CPU device runs both sides of a branch under masks anyway.
      // (The reference's skip of power > 0 is left out: the conic is positive definite, so
      // power is at most a rounding error above 0.)
      bool hit = alpha >= MIN_ALPHA;
      bool take = hit && next >= MIN_TRANSMITTANCE;
      C[r] += (take ? a : 0.0) * color;
      T[r] = take ? next : (hit ? -abs(T[r]) : T[r]);
      most = max(most, T[r]);
      e *= ratio;
      ratio *= shrink;
    }
    live = most > 0.0;
  }
  for (uint r = 0u; r < ROWS; ++r)
    if (first.x < size.x && first.y + int(r) < size.y) imageStore(target, first + ivec2(0, r), vec4(C[r], 1.0 - abs(T[r])));
}
