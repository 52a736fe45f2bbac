#version 450
#extension GL_GOOGLE_include_directive : require
// EWA projection of each transformed Gaussian, as the INRIA rasterizer does it (1.3x frustum
// clamp before the Jacobian, 0.3 px low-pass), plus its colour and the quad it is drawn on.
// Writes the depth sort key (all ones for culled Gaussians, so they sort last) and counts the
// visible splats' vertices into the indirect draw. Built a second time with TEXEL_READS for CPU
// devices, which gather texels as vectors but read storage buffers lane by lane.
#ifdef SUBGROUP_COUNTS
#extension GL_KHR_shader_subgroup_arithmetic : require
#endif
#include "common.glsl"
#include "sh.glsl"

layout(local_size_x = 256) in;
#ifdef TEXEL_READS
layout(binding = BINDING_GAUSSIAN_TEXELS) uniform samplerBuffer gaussianTexels;
layout(binding = BINDING_WORLD_TEXELS) uniform samplerBuffer worldTexels;
layout(binding = BINDING_SH_TEXELS) uniform samplerBuffer shTexels;  // shStride / 4 a Gaussian
#define SCALE_OPACITY(i) texelFetch(gaussianTexels, int(3u * (i) + 2u))
#define WORLD(i) WorldGaussian(texelFetch(worldTexels, int(2u * (i))), texelFetch(worldTexels, int(2u * (i) + 1u)))
vec4 shTexel[MAX_SH_TEXELS];  // this Gaussian's coefficients, read in whole texels
#define SH(o) shTexel[(o) / 4u][(o) % 4u]
#else
layout(std430, binding = BINDING_GAUSSIANS) readonly buffer Gaussians { Gaussian gaussians[]; };
layout(std430, binding = BINDING_SH) readonly buffer SH { float sh[]; };
layout(std430, binding = BINDING_WORLD) readonly buffer World { WorldGaussian world[]; };
#define SCALE_OPACITY(i) gaussians[i].scaleOpacity
#define WORLD(i) world[i]
#define SH(o) sh[o]
#endif
layout(std430, binding = BINDING_NODES) readonly buffer Nodes { Node nodes[]; };
layout(std430, binding = BINDING_SPLATS) writeonly buffer Splats { Splat splats[]; };
layout(std430, binding = BINDING_KEYS_IN) writeonly buffer Keys { uint keys[]; };
layout(std430, binding = BINDING_VALUES_IN) writeonly buffer Values { uint values[]; };
DRAW_BUFFER

layout(push_constant) uniform View {
  mat4 worldToCamera;
  vec4 intrinsics;  // fx, fy, cx, cy
  vec4 eye;         // camera centre in world space
  vec4 limits;      // 1.3 tan(fovx/2), 1.3 tan(fovy/2), width, height
  uvec4 counts;     // Gaussians, (unused: the SH degree is SH_DEGREE), flags, nodes
} view;

// The scene's SH degree, fixed when the pipeline is made: a CPU device runs every branch under
// masks, so a runtime degree would cost degree 3's reads and arithmetic for every scene.
layout(constant_id = 0) const uint SH_DEGREE = 3u;
const uint FLAG_COLOR_BY_NODE = 1u;
const uint FLAG_HIGHLIGHT = 2u;
const uint FLAG_COUNT_TILES = 4u;  // the compute raster's pair count
const float NEAR_PLANE = 0.2;
const float LOW_PASS = 0.3;
const float TILE = float(TILE_SIZE);
const vec3 HIGHLIGHT_COLOR = vec3(1.0, 0.62, 0.1);
const vec3 POINTED_COLOR = vec3(1.0, 1.0, 1.0);

vec3 shCoefficient(uint base, uint k) {
  uint o = base + 3u * k;
  return vec3(SH(o), SH(o + 1u), SH(o + 2u));
}

mat3 quatToMat(vec4 q) {
  float x = q.x, y = q.y, z = q.z, w = q.w;
  return mat3(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y),
              2.0 * (x * y - w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + w * x),
              2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y));
}

float tileEdge(float pixel, float tiles) { return clamp(floor(pixel / TILE), 0.0, tiles); }

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= view.counts.x) return;
  keys[i] = 0xffffffffu;
  values[i] = i;

  WorldGaussian w = WORLD(i);
  vec3 v = (view.worldToCamera * vec4(w.posNode.xyz, 1.0)).xyz;
  if (v.z <= NEAR_PLANE) return;
  vec4 so = SCALE_OPACITY(i);
  float opacity = so.w;
  if (opacity < MIN_ALPHA) return;  // can never pass the skip threshold

  mat3 M = quatToMat(normalize(w.rot)) * mat3(so.x, 0.0, 0.0, 0.0, so.y, 0.0, 0.0, 0.0, so.z);
  mat3 sigma = M * transpose(M);
  float fx = view.intrinsics.x, fy = view.intrinsics.y;
  // About the frustum's centre, as Camera::frustumCentreX/Y (off the axis for a headset's eye).
  vec2 centre = (0.5 * view.limits.zw - view.intrinsics.zw) / view.intrinsics.xy;
  float tx = clamp(v.x / v.z, centre.x - view.limits.x, centre.x + view.limits.x) * v.z;
  float ty = clamp(v.y / v.z, centre.y - view.limits.y, centre.y + view.limits.y) * v.z;
  mat3 W = mat3(view.worldToCamera);
  vec3 t0 = vec3(fx / v.z, 0.0, -fx * tx / (v.z * v.z)) * W;
  vec3 t1 = vec3(0.0, fy / v.z, -fy * ty / (v.z * v.z)) * W;
  float a = dot(t0, sigma * t0) + LOW_PASS;
  float b = dot(t0, sigma * t1);
  float c = dot(t1, sigma * t1) + LOW_PASS;
  float det = a * c - b * b;
  if (det <= 0.0) return;
  float mid = 0.5 * (a + c);
  float radius = ceil(3.0 * sqrt(mid + sqrt(max(0.1, mid * mid - det))));
  vec2 center = vec2(fx * v.x / v.z + view.intrinsics.z, fy * v.y / v.z + view.intrinsics.w);

  // The INRIA rasterizer evaluates a Gaussian on every pixel of the 16x16 tiles its 3-sigma
  // square touches and skips alpha < 1/255. The quad is that tile rectangle cut down to the
  // ellipse outside which alpha < 1/255, so both touch exactly the same pixels.
  vec2 size = view.limits.zw;
  vec2 tiles = ceil(size / TILE);
  vec2 tileMin = vec2(tileEdge(center.x - radius, tiles.x), tileEdge(center.y - radius, tiles.y));
  vec2 tileMax = vec2(tileEdge(center.x + radius + TILE, tiles.x), tileEdge(center.y + radius + TILE, tiles.y));
  if (any(greaterThanEqual(tileMin, tileMax))) return;
  float level = 2.0 * log(opacity / MIN_ALPHA);
  vec2 extent = sqrt(level * vec2(a, c));
  vec2 lo = max(max(center - extent, tileMin * TILE), vec2(0.0));
  vec2 hi = min(min(center + extent, tileMax * TILE), size);
  if (any(greaterThanEqual(ceil(lo - 0.5), ceil(hi - 0.5)))) return;  // covers no pixel centre

  uint node = floatBitsToUint(w.posNode.w);
  vec3 color;
  bool known = node < view.counts.w;
  if ((view.counts.z & FLAG_COLOR_BY_NODE) != 0u && known) {
    color = nodes[node].color.rgb;
  } else {
    uint degree = SH_DEGREE;
    uint stride = shStride(degree);
#ifdef TEXEL_READS
    // Four floats a read instead of one: a quarter of the reads, which a CPU device pays for.
    for (uint t = 0u; t < MAX_SH_TEXELS; ++t)
      if (t < stride / 4u) shTexel[t] = texelFetch(shTexels, int(i * (stride / 4u) + t));
    uint base = 0u;
#else
    uint base = i * stride;
#endif
    color = evalSH(degree, base, normalize(w.posNode.xyz - view.eye.xyz));
  }
  float mark = known ? nodes[node].color.w : 0.0;
  if ((view.counts.z & FLAG_HIGHLIGHT) != 0u && mark > 0.25)
    color = mark > 0.75 ? mix(color, HIGHLIGHT_COLOR, 0.5) : mix(color, POINTED_COLOR, 0.35);

  splats[i] = Splat(vec4(center, v.z, w.posNode.w), vec4(vec3(c, -b, a) / det, opacity),
                    vec4(color, 1.0), vec4(lo, hi));
  keys[i] = floatBitsToUint(v.z);
#ifdef SUBGROUP_COUNTS
  // One atomic a subgroup, not one a splat: a CPU device's threads contend for the counters.
  uint vertices = subgroupAdd(QUAD_VERTICES);
  if (subgroupElect()) atomicAdd(draw.vertexCount, vertices);
#else
  atomicAdd(draw.vertexCount, QUAD_VERTICES);
#endif
  if ((view.counts.z & FLAG_COUNT_TILES) != 0u) {
    uvec4 t = splatTiles(vec4(lo, hi));
    uint pairs = (t.z - t.x) * (t.w - t.y);
#ifdef SUBGROUP_COUNTS
    pairs = subgroupAdd(pairs);
    if (!subgroupElect()) return;
#endif
    uint before = atomicAdd(draw.tilePairs, pairs);
    if (before + pairs < before) atomicOr(draw.tilePairsWrapped, 1u);  // 2^32 pairs or more
  }
}
