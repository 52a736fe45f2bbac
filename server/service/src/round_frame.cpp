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

const wire::delta::Codes* DeltaHistory::find(uint64_t id) const {
  if (id == 0) return nullptr;
  for (const Kept& k : kept_)
    if (k.id == id) return &k.codes;
  return nullptr;
}

void DeltaHistory::add(uint64_t id, wire::delta::Codes codes) {
  kept_[next_] = {id, std::move(codes)};
  next_ = (next_ + 1) % kRounds;
}

grpc::ByteBuffer RoundFrame::message(const wire::FrameFormat& format, uint64_t seq, uint64_t before,
                                     uint64_t beforeThat) {
  const bool isDelta = format.encoding == v1::FRAME_ENCODING_COMPACT_DELTA;
  // This round's codes join the history first: the slot they take may be the oldest base's.
  if (isDelta && !codes_) {
    history_.add(id_, wire::delta::quantise(frame_, anchors_, history_.grid()));
    codes_ = history_.find(id_);
  }
  const wire::delta::Codes* base = isDelta ? history_.find(before) : nullptr;
  const wire::delta::Codes* prior = base ? history_.find(beforeThat) : nullptr;
  const uint64_t baseId = base ? before : 0, priorId = prior ? beforeThat : 0;
  const Body* body = nullptr;
  for (const Body& b : bodies_)
    if (b.format == format && b.base == baseId && b.prior == priorId) body = &b;
  if (!body) {
    v1::MotionFrame m;
    if (isDelta) {
      const wire::delta::Codes against = base ? wire::delta::predict(*base, prior) : wire::delta::Codes();
      wire::encodeDeltaFrame(frame_, format.includeLocal, history_.grid(), *codes_, base ? &against : nullptr, &m);
      m.set_frame_id(id_);
      m.set_base_frame_id(baseId);
      m.set_prior_frame_id(priorId);
    } else {
      wire::encodeFrame(frame_, format, anchors_, &m);
    }
    m.set_server_time_us(serverTimeUs_);
    std::string bytes = m.SerializeAsString();
    bodies_.push_back({format, baseId, priorId, grpc::Slice(std::move(bytes))});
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
