#pragma once
// Conversions between the motion model's types and the mhg.v1 wire messages. Included only
// by the translation units that talk gRPC (server service, mhg-ctl, clients' sessions).
#include <string>
#include <vector>

#include "mhg/hierarchy/controls.h"
#include "mhg/hierarchy/motion_engine.h"
#include "mhg/scene/gaussian_cloud.h"
#include "mhg/v1/motion.pb.h"
#include "mhg/wire/delta_frame.h"

namespace mhg::wire {

constexpr int kGlobalFloats = 7;  // qw qx qy qz tx ty tz
constexpr int kLocalFloats = 10;  // qw qx qy qz px py pz tx ty tz

v1::Vec3 toProto(const Vec3& v);
Vec3 fromProto(const v1::Vec3& v);
v1::EdgeType toProto(EdgeType e);
v1::FreezeMode toProto(FreezeMode m);

v1::Node toProto(const MotionNode& n);
// Throws std::invalid_argument on an unknown edge type.
MotionNode fromProto(const v1::Node& n);

// What a stream asked its frames to carry.
struct FrameFormat {
  v1::FrameEncoding encoding = v1::FRAME_ENCODING_FLOAT;
  bool includeLocal = false;  // local motion, always as floats
  bool operator==(const FrameFormat& o) const { return encoding == o.encoding && includeLocal == o.includeLocal; }
};
// The format a subscribe or pull asks for (an encoding this build does not know: floats).
FrameFormat frameFormat(v1::FrameEncoding encoding, bool includeLocal);

// Fills the frame message (the transforms as `format` says: `global` or `compact`, which needs
// every node's anchor; `local` when asked); seq and timestamps are the caller's. A delta
// format's frames are a push round's (RoundFrame): alone, a frame asked for so is `compact`.
void encodeFrame(const MotionFrame& frame, const FrameFormat& format, const std::vector<Vec3>& anchors,
                 v1::MotionFrame* out);
// A delta frame's message (time, version, node count, `compact_delta`, `local` when asked):
// `now` against `against` (delta::predict; nullptr: a key frame). Ids, seq and timestamps are
// the caller's.
void encodeDeltaFrame(const MotionFrame& frame, bool includeLocal, const delta::Grid& grid, const delta::Codes& now,
                      const delta::Codes* against, v1::MotionFrame* out);
// Decodes a frame, float, compact or a delta key frame (with `anchors`, the scene's node
// anchors); false if the byte fields do not match node_count, a compact frame comes without
// the anchors to decode it, or a delta frame needs its base (FrameDecoder).
bool decodeFrame(const v1::MotionFrame& in, const std::vector<Vec3>& anchors, MotionFrame* out);
// Float frames only (tools that never ask for the compact encodings).
bool decodeFrame(const v1::MotionFrame& in, MotionFrame* out);

// Decodes one stream's frames in their order, deltas included: a delta frame decodes on top
// of the frame before it, which must be its base, and of the one before that when it names it
// as its prior. Reset it for a new stream.
class FrameDecoder {
 public:
  explicit FrameDecoder(std::vector<Vec3> anchors = {}) : anchors_(std::move(anchors)) {}
  // False with `error` saying why (the frame is then dropped and the bases kept).
  bool decode(const v1::MotionFrame& in, MotionFrame* out, std::string* error);
  void reset() { last_ = before_ = Kept(); }

 private:
  struct Kept {
    uint64_t id = 0;  // frame_id of a delta-encoded frame decoded, 0: none
    delta::Grid grid;
    delta::Codes codes;
  };
  // decode() on `last` and `before` (decodeFrame: empty ones, so key frames only).
  static bool decode(const v1::MotionFrame& in, const std::vector<Vec3>& anchors, Kept& last, Kept& before,
                     MotionFrame* out, std::string* error);
  friend bool decodeFrame(const v1::MotionFrame& in, const std::vector<Vec3>& anchors, MotionFrame* out);

  std::vector<Vec3> anchors_;
  Kept last_, before_;  // the last two
};
// Every node's anchor, in id order: what the compact encoding is relative to.
std::vector<Vec3> anchorsOf(const MotionTree& tree);

// `sceneTime` is the playback clock's time when the server's wall clock read `serverTimeUs`.
void encodeState(const ControlState& state, double sceneTime, int64_t serverTimeUs, v1::ControlState* out);
// The state as a client sees it (no held predictions; playback anchored at `wall` seconds).
ControlState decodeState(const v1::ControlState& in, double wall);

// Blocks of Gaussians [first, first+count) for the scene download, and their assembly.
void encodeGaussians(const GaussianCloud& cloud, size_t first, size_t count, v1::GaussianBlock* out);
// Appends a block to `cloud` (sized beforehand); false if the block is inconsistent.
bool decodeGaussians(const v1::GaussianBlock& block, GaussianCloud* cloud, std::string* error);

}  // namespace mhg::wire
