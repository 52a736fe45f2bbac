// Shared declarations of the splat pipeline's buffers. One descriptor set, fixed bindings:
// every pass declares only the bindings it touches.

// Canonical Gaussian: position and node id (bits in w), rotation quaternion (x, y, z, w),
// linear scales and opacity (activations applied at upload).
struct Gaussian {
  vec4 posNode;
  vec4 rot;
  vec4 scaleOpacity;
};

// Per-node global transform x -> R x + t (rotation as x, y, z, w) and display colour; colour.w
// is 1 for nodes in the highlighted selection, 0.5 for those a pointer is on.
struct Node {
  vec4 rot;
  vec4 trans;
  vec4 color;
};

// A Gaussian after its node's transform.
struct WorldGaussian {
  vec4 posNode;
  vec4 rot;
};

// Alpha below this is skipped, as the reference rasterizer does.
const float MIN_ALPHA = 1.0 / 255.0;

// A projected splat: pixel centre, view depth and node bits; conic and opacity; colour; the
// pixel rectangle its quad covers (x0, y0, x1, y1).
struct Splat {
  vec4 centerDepth;
  vec4 conicOpacity;
  vec4 color;
  vec4 rect;
};

#define BINDING_GAUSSIANS 0
#define BINDING_SH 1
#define BINDING_NODES 2
#define BINDING_WORLD 3
#define BINDING_SPLATS 4
#define BINDING_KEYS_IN 5
#define BINDING_VALUES_IN 6
#define BINDING_KEYS_OUT 7
#define BINDING_VALUES_OUT 8
#define BINDING_HISTOGRAM 9
#define BINDING_DRAW 10
#define BINDING_PICK 11
// The splats again, as RGBA32F texels (four per splat) for the compute raster: a CPU device
// fetches texels with vector gathers, where storage-buffer reads go lane by lane.
#define BINDING_SPLAT_TEXELS 12
#define BINDING_ORDER_TEXELS 13  // the depth order (the sort's values) as R32_UINT texels
// The projection's inputs as texels, read so on CPU devices (project.comp with TEXEL_READS).
#define BINDING_GAUSSIAN_TEXELS 14  // RGBA32F, three per Gaussian
#define BINDING_WORLD_TEXELS 15     // RGBA32F, two per Gaussian
#define BINDING_SH_TEXELS 16        // RGBA32F, shStride / 4 per Gaussian (sh.glsl)

// Set 1, the compute raster's, one per target: the image it writes, the per-(tile, chunk)
// counts that become the tiles' list ends, the tile lists (tile entries), the frame's pair
// count the host reads to size the lists, and the visible splats copied into depth order.
#define BINDING_TARGET 0
#define BINDING_TILE_COUNTS 1
#define BINDING_TILE_ENTRIES 2
#define BINDING_BIN_INFO 3
#define BINDING_ENTRY_TEXELS 4  // the tile entries as RGBA32UI texels, for the raster
#define BINDING_SORTED_SPLATS 5  // the visible splats in depth order as binned splats, for the walk
#define BINDING_SORTED_TEXELS 6  // the same as RGBA32UI texels, BINNED_TEXELS per splat

// The indirect draw the projection pass fills: six vertices (two triangles) per visible splat,
// in one instance. One large draw, not one instance per splat: CPU drivers (lavapipe) pay a
// fixed cost per instance. For the compute raster it also counts the (splat, raster tile)
// pairs of the view, so binning knows before it starts whether the tile lists can hold them.
#define DRAW_BUFFER layout(std430, binding = BINDING_DRAW) buffer Draw { uint vertexCount; uint instanceCount; uint firstVertex; uint firstInstance; uint tilePairs; uint tilePairsWrapped; } draw;

// Screen tiles, as the reference rasterizer's (common/splat: kTileSize).
#define TILE_SIZE 16u
// The compute raster's tiles: 8x8, a quarter of the reference's, so a tile's pixels evaluate
// fewer splats that miss them; any size dividing TILE_SIZE gives the reference's image, since
// a splat's rectangle lies inside its reference tiles.
#define RASTER_TILE 8u
// Tiles side by side in one raster workgroup: fewer, larger workgroups cost a CPU device less
// to start (two: 15% off the raster at 30K on lavapipe; four: no better; eight: 0.2-0.4 ms
// off at 30K and 100K; sixteen: 1.2 ms off at 340K, the same at 30K; 32: no better).
#define RASTER_TILES_PER_GROUP 16u
// The compute raster bins the depth-ordered splats in contiguous chunks (a power of two up
// to 256, chosen per frame), one invocation each, so each chunk's tile entries come out in
// depth order with no atomics and no sort. The counts are tile-major, one per chunk and tile,
// scanned by the radix scan in blocks of 256 (so the tiles are padded to whole blocks).
//
// Mesa's llvmpipe (lavapipe) ends a shader invocation's loops after 65535 iterations in all,
// so a walk or a tile list longer than that would be cut short without a word. The walk
// counts its iterations and the raster its list, and both report to the host what would not
// fit: it then walks in more, shorter chunks, or refuses the view.
#define LOOP_BUDGET 60000u
#define TRUNCATED_WALK 1u
#define TRUNCATED_LIST 2u
#define BIN_INFO_BUFFER layout(std430, set = 1, binding = BINDING_BIN_INFO) buffer BinInfo { uint pairs; uint wrapped; uint visible; uint truncated; } info;

// Keys radix-sorted 8 bits per pass; a workgroup handles RADIX_ITEMS keys per thread.
#define QUAD_VERTICES 6u
#define RADIX_WORKGROUP 256
#define RADIX_ITEMS 16
#define RADIX_BLOCK (RADIX_WORKGROUP * RADIX_ITEMS)
// The compute raster's scan of its tile counts: runs of SCAN_RUN counts (tile_runs.comp).
#define SCAN_RUN 64u
// The CPU devices' sort (radix_serial.comp): runs of keys, one per invocation.
#define SERIAL_WORKGROUP 8

vec3 quatRotate(vec4 q, vec3 v) {
  vec3 t = 2.0 * cross(q.xyz, v);
  return v + q.w * t + cross(q.xyz, t);
}

vec4 quatMul(vec4 a, vec4 b) {
  return vec4(a.w * b.xyz + b.w * a.xyz + cross(a.xyz, b.xyz), a.w * b.w - dot(a.xyz, b.xyz));
}

// A tile entry: what the blending needs of a splat, copied into each of its tiles' lists by
// the binning (which reads the splat anyway), so the raster reads its lists in order instead of
// chasing indices into the splats, whose random reads a CPU device stalls on. Two RGBA32UI
// texels: centre and conic's x, y; conic's z, opacity and the colour as half floats.
#define ENTRY_TEXELS 2u
void packTileEntry(vec4 centerDepth, vec4 conicOpacity, vec4 color, out uvec4 e0, out uvec4 e1) {
  e0 = uvec4(floatBitsToUint(centerDepth.xy), floatBitsToUint(conicOpacity.xy));
  e1 = uvec4(floatBitsToUint(conicOpacity.zw), packHalf2x16(color.rg), packHalf2x16(vec2(color.b, 0.0)));
}
void unpackTileEntry(uvec4 e0, uvec4 e1, out vec2 center, out vec4 conicOpacity, out vec3 color) {
  center = uintBitsToFloat(e0.xy);
  conicOpacity = vec4(uintBitsToFloat(e0.zw), uintBitsToFloat(e1.xy));
  color = vec3(unpackHalf2x16(e1.z), unpackHalf2x16(e1.w).x);
}

// A binned splat: what the binning walk needs of a visible splat, made once by the depth-order
// copy (splat_gather.comp) rather than at each of the walk's steps (a CPU device runs a branch's
// body at every step, taken or not): its tile entry's two texels, then its tiles (splatTiles).
#define BINNED_TEXELS 3u

// The raster tiles [xy, zw) holding the pixels whose centres a splat's rectangle covers.
uvec4 splatTiles(vec4 rect) {
  uvec2 first = uvec2(ceil(rect.xy - 0.5)), end = uvec2(ceil(rect.zw - 0.5));  // pixels [first, end)
  return uvec4(first / RASTER_TILE, (end + RASTER_TILE - 1u) / RASTER_TILE);
}
