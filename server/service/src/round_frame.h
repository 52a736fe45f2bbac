#pragma once
// One push round's frame as its streams send it: evaluated once, and serialised once per
// format the round's streams asked for, so a thousand streams at one rate share one encoding
// and each costs a reference to its bytes and a few bytes of its own (the stream's seq).
// Made and used on the scheduler's thread, for one round; a stream may keep its ByteBuffer
// (it holds a reference to the body) past the round. Delta frames are against the two rounds
// the stream sent before, so they are shared by the streams that sent the same rounds: one
// body per format, base and prior.
#include <grpcpp/grpcpp.h>

#include <array>
#include <vector>

#include "mhg/hierarchy/motion_engine.h"
#include "mhg/wire/convert.h"

namespace mhg::server {

// The codes of the last rounds that had delta streams, for the deltas against them. The
// scheduler's thread only.
class DeltaHistory {
 public:
  explicit DeltaHistory(const wire::delta::Grid& grid) : grid_(grid) {}
  const wire::delta::Grid& grid() const { return grid_; }
  // Round `id`'s codes, or nullptr for a round not kept (older than the last kRounds kept).
  const wire::delta::Codes* find(uint64_t id) const;
  void add(uint64_t id, wire::delta::Codes codes);

  // A stream at 1/kRounds of the fastest rate, or that far behind, gets key frames.
  static constexpr size_t kRounds = 16;

 private:
  struct Kept {
    uint64_t id = 0;
    wire::delta::Codes codes;
  };
  wire::delta::Grid grid_;
  std::array<Kept, kRounds> kept_;
  size_t next_ = 0;
};

class RoundFrame {
 public:
  // `id` names the round to the delta frames of later rounds (nonzero).
  RoundFrame(const MotionFrame& frame, uint64_t id, int64_t serverTimeUs, const std::vector<Vec3>& anchors,
             DeltaHistory& history)
      : frame_(frame), id_(id), serverTimeUs_(serverTimeUs), anchors_(anchors), history_(history) {}

  uint64_t id() const { return id_; }
  // The whole MotionFrame message for `format` with this stream's `seq`: the shared body
  // (every field but seq, made on the first ask for the format and base) after the seq field.
  // Protobuf fields may come in any order, so the two slices are one valid message. `before`
  // and `beforeThat` are the rounds the stream sent just before this one (0: none): a delta
  // frame's base and prior where the history still holds them (without a base the frame is a
  // key frame; without a prior, against the base as it is).
  grpc::ByteBuffer message(const wire::FrameFormat& format, uint64_t seq, uint64_t before = 0, uint64_t beforeThat = 0);
  // How many bodies this round serialised (one per distinct format, base and prior asked for).
  size_t encodings() const { return bodies_.size(); }

 private:
  struct Body {
    wire::FrameFormat format;
    uint64_t base, prior;
    grpc::Slice bytes;
  };
  const MotionFrame& frame_;
  uint64_t id_;
  int64_t serverTimeUs_;
  const std::vector<Vec3>& anchors_;
  DeltaHistory& history_;
  const wire::delta::Codes* codes_ = nullptr;  // this round's, once a delta stream asks
  std::vector<Body> bodies_;
};

// The whole message of `frame` for one stream alone (a pull's answer, GetFrame).
grpc::ByteBuffer serializeFrame(const v1::MotionFrame& frame);

}  // namespace mhg::server
