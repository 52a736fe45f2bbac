#pragma once
// One push round's frame as its streams send it: evaluated once, and serialised once per
// format the round's streams asked for, so a thousand streams at one rate share one encoding
// and each costs a reference to its bytes and a few bytes of its own (the stream's seq).
// Made and used on the scheduler's thread, for one round; a stream may keep its ByteBuffer
// (it holds a reference to the body) past the round.
#include <grpcpp/grpcpp.h>

#include <vector>

#include "mhg/hierarchy/motion_engine.h"
#include "mhg/wire/convert.h"

namespace mhg::server {

class RoundFrame {
 public:
  RoundFrame(const MotionFrame& frame, int64_t serverTimeUs, const std::vector<Vec3>& anchors)
      : frame_(frame), serverTimeUs_(serverTimeUs), anchors_(anchors) {}

  // The whole MotionFrame message for `format` with this stream's `seq`: the shared body
  // (every field but seq, made on the first ask for the format) after the seq field. Protobuf
  // fields may come in any order, so the two slices are one valid message.
  grpc::ByteBuffer message(const wire::FrameFormat& format, uint64_t seq);
  // How many bodies this round serialised (one per distinct format asked for).
  size_t encodings() const { return bodies_.size(); }

 private:
  struct Body {
    wire::FrameFormat format;
    grpc::Slice bytes;
  };
  const MotionFrame& frame_;
  int64_t serverTimeUs_;
  const std::vector<Vec3>& anchors_;
  std::vector<Body> bodies_;
};

// The whole message of `frame` for one stream alone (a pull's answer, GetFrame).
grpc::ByteBuffer serializeFrame(const v1::MotionFrame& frame);

}  // namespace mhg::server
