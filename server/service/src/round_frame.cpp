#include "round_frame.h"

#include <google/protobuf/io/coded_stream.h>

namespace mhg::server {
namespace {

// Field 1 (seq) as protobuf writes it: the tag, then the varint.
grpc::Slice seqField(uint64_t seq) {
  uint8_t bytes[1 + 10];
  bytes[0] = (v1::MotionFrame::kSeqFieldNumber << 3) | 0;  // wire type 0: varint
  uint8_t* end = google::protobuf::io::CodedOutputStream::WriteVarint64ToArray(seq, bytes + 1);
  return grpc::Slice(bytes, static_cast<size_t>(end - bytes));
}

}  // namespace

grpc::ByteBuffer RoundFrame::message(const wire::FrameFormat& format, uint64_t seq) {
  const Body* body = nullptr;
  for (const Body& b : bodies_)
    if (b.format == format) body = &b;
  if (!body) {
    v1::MotionFrame m;
    wire::encodeFrame(frame_, format, anchors_, &m);
    m.set_server_time_us(serverTimeUs_);
    std::string bytes = m.SerializeAsString();
    bodies_.push_back({format, grpc::Slice(std::move(bytes))});
    body = &bodies_.back();
  }
  const grpc::Slice slices[2] = {seqField(seq), body->bytes};
  return grpc::ByteBuffer(slices, 2);
}

grpc::ByteBuffer serializeFrame(const v1::MotionFrame& frame) {
  std::string bytes = frame.SerializeAsString();
  grpc::Slice slice(std::move(bytes));
  return grpc::ByteBuffer(&slice, 1);
}

}  // namespace mhg::server
