#pragma once
// Conversions between the motion model's types and the mhg.v1 wire messages. Included only
// by the translation units that talk gRPC (server service, mhg-ctl, clients' sessions).
#include <string>
#include <vector>

#include "mhg/hierarchy/controls.h"
#include "mhg/hierarchy/motion_engine.h"
#include "mhg/scene/gaussian_cloud.h"
#include "mhg/v1/motion.pb.h"

namespace mhg::wire {

constexpr int kGlobalFloats = 7;   // qw qx qy qz tx ty tz
constexpr int kLocalFloats = 10;   // qw qx qy qz px py pz tx ty tz

v1::Vec3 toProto(const Vec3& v);
Vec3 fromProto(const v1::Vec3& v);
v1::EdgeType toProto(EdgeType e);
v1::FreezeMode toProto(FreezeMode m);

v1::Node toProto(const MotionNode& n);
// Throws std::invalid_argument on an unknown edge type.
MotionNode fromProto(const v1::Node& n);

// Fills the frame message (global always, local when asked); seq and timestamps are the caller's.
void encodeFrame(const MotionFrame& frame, bool includeLocal, v1::MotionFrame* out);
// Decodes a frame; returns false if the byte fields do not match node_count.
bool decodeFrame(const v1::MotionFrame& in, MotionFrame* out);

// `sceneTime` is the playback clock's time when the server's wall clock read `serverTimeUs`.
void encodeState(const ControlState& state, double sceneTime, int64_t serverTimeUs, v1::ControlState* out);
// The state as a client sees it (no held predictions; playback anchored at `wall` seconds).
ControlState decodeState(const v1::ControlState& in, double wall);

// Blocks of Gaussians [first, first+count) for the scene download, and their assembly.
void encodeGaussians(const GaussianCloud& cloud, size_t first, size_t count, v1::GaussianBlock* out);
// Appends a block to `cloud` (sized beforehand); false if the block is inconsistent.
bool decodeGaussians(const v1::GaussianBlock& block, GaussianCloud* cloud, std::string* error);

}  // namespace mhg::wire
