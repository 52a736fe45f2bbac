#pragma once
// The compact frame encoding of node transforms (negotiated per stream; the float encoding
// stays the default and the reference). Per node 10 bytes:
//   - the rotation as a smallest-three quaternion in 32 bits: bits 30-31 the index (w x y z)
//     of the largest component, made positive (q and -q are one rotation), then the other
//     three in order, 10 bits each, quantised uniformly over [-1/sqrt2, 1/sqrt2];
//   - the node's anchor as moved (R a + t) as three 16-bit codes inside the frame's own box of
//     moved anchors, so a rotation's error moves a Gaussian by the error times its distance to
//     its node's anchor, never by its distance to the origin.
// The frame starts with the box: lo[3] and step[3] as float32 (24 bytes). All little-endian.
// The decoder needs the anchors (from the scene's hierarchy), t = a' - R a.
#include <cstdint>
#include <string>
#include <vector>

#include "mhg/hierarchy/motion_engine.h"

namespace mhg::wire::compact {

constexpr size_t kHeaderBytes = 24;
constexpr size_t kNodeBytes = 10;
constexpr int kComponentBits = 10;

// Largest angle between a unit quaternion and its decoded 32-bit code, in radians (proved in
// the source; `CompactFrame.RotationErrorIsWithinItsBound` checks it on random rotations).
double rotationErrorBound();

uint32_t packRotation(const Quat& q);
Quat unpackRotation(uint32_t code);

// The frame's global transforms, given each node's anchor (same order, same count).
void encode(const MotionFrame& frame, const std::vector<Vec3>& anchors, std::string* out);

// Decodes the global transforms into out->nodes (resized to anchors.size()); false with
// `error` set when the bytes do not fit the node count or the box is not finite.
bool decode(const std::string& in, const std::vector<Vec3>& anchors, MotionFrame* out, std::string* error);

// Largest error of a decoded moved anchor per axis for these bytes (half a step, plus the
// float rounding of the box), in scene units; 0 for bytes decode() refuses.
double translationErrorBound(const std::string& in);

}  // namespace mhg::wire::compact
