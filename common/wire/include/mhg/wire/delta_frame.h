#pragma once
// The delta frame encoding (FRAME_ENCODING_COMPACT_DELTA, negotiated per stream): node
// transforms as codes on a grid fixed for the server's life, each frame against a prediction
// from the frames its stream sent before it (its base, and the one before that: the motion
// continued at the speed between them), so a still node costs 2 bits and a moving one what
// its codes differ from the prediction by. Lossless against the codes: a frame decoded from a
// delta equals the same frame sent whole, so the error bounds are the codes' own.
//   - rotation: the compact encoding's 32-bit smallest-three code (compact_frame.h);
//   - position: the node's anchor as moved (R a + t), one signed 32-bit code per axis on the
//     grid (lo + code * step), so no box is needed per frame and codes compare across frames.
// Bytes: lo[3] and step as float32 (16), then rotationBits as one byte, then a little-endian
// bit stream: a 2-bit tag per node (0 the prediction, 1 rotation off the prediction by a
// delta in its three components of rotationBits signed bits, 2 a whole new rotation code in
// 32 bits), then per such node its position's width w (5 bits), its rotation's delta or code,
// and its position's three deltas in w signed bits each. Without a base (a stream's first
// frame, or one after a gap the server no longer holds) the prediction is all zero codes: a
// key frame.
#include <cstdint>
#include <string>
#include <vector>

#include "mhg/hierarchy/motion_engine.h"

namespace mhg::wire::delta {

constexpr size_t kHeaderBytes = 17;

// Where position codes live: lo + code * step on every axis.
struct Grid {
  float lo[3] = {0.0f, 0.0f, 0.0f};
  float step = 0.0f;
  bool operator==(const Grid& o) const {
    return lo[0] == o.lo[0] && lo[1] == o.lo[1] && lo[2] == o.lo[2] && step == o.step;
  }
};
// 65535 steps across the longest side of a scene's bounds (a degenerate box: 1e-6 a step).
Grid gridFor(const Vec3& boundsMin, const Vec3& boundsMax);

// One frame's codes: a rotation code and three position codes per node.
struct Codes {
  std::vector<uint32_t> rotation;
  std::vector<int32_t> position;  // 3 per node
  size_t size() const { return rotation.size(); }
};
Codes quantise(const MotionFrame& frame, const std::vector<Vec3>& anchors, const Grid& grid);

// What a frame is sent against: `base` (the frame before it), moved on by as much again as
// it moved from `prior` (the frame before that; nullptr: none, `base` as it is). A rotation
// whose largest component changed between them is predicted as `base`'s.
Codes predict(const Codes& base, const Codes* prior);

// `now` against `against` (a prediction; nullptr or a different node count: a key frame).
void encode(const Grid& grid, const Codes& now, const Codes* against, std::string* out);
// The codes `in` carries on top of `against` (nullptr: all zero codes, a key frame), and the
// grid it was written on; false with `error` set for bytes that do not fit `nodes`, widths
// beyond their range, a reserved tag, codes beyond the grid's range, or a frame on another
// grid than `againstGrid`.
bool decode(const std::string& in, size_t nodes, const Codes* against, const Grid* againstGrid, Grid* grid, Codes* out,
            std::string* error);
// The global transforms the codes stand for (out->nodes resized to the anchors').
void toFrame(const Grid& grid, const Codes& codes, const std::vector<Vec3>& anchors, MotionFrame* out);

// Largest error of a decoded moved anchor per axis for these codes, in scene units (half a
// step plus the arithmetic's rounding); rotations are within compact::rotationErrorBound().
double translationErrorBound(const Grid& grid, const Codes& codes);

}  // namespace mhg::wire::delta
