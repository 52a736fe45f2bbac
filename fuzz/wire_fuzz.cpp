// Every message a client can send, decoded from any bytes the way the server decodes it:
// the first byte picks the message, the rest is its wire form. A command decodes and passes
// the command table's checks or says why not, and one that passes encodes back to itself;
// frames (float, compact and delta, a delta also on a base of the id it names) and states
// decode or say they do not, and a decoded compact or delta frame holds finite translations
// and unit rotations.
#include <cmath>
#include <memory>

#include "mhg/control/command_table.h"
#include "mhg/control/command_text.h"
#include "mhg/v1/motion.pb.h"
#include "mhg/wire/commands.h"
#include "mhg/wire/convert.h"

namespace v1 = mhg::v1;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t kind = data[0] % 11;
  ++data;
  --size;
  std::unique_ptr<google::protobuf::Message> m;
  switch (kind) {
    case 0:
      m = std::make_unique<v1::SelectRequest>();
      break;
    case 1:
      m = std::make_unique<v1::FreezeRequest>();
      break;
    case 2:
      m = std::make_unique<v1::OffsetRequest>();
      break;
    case 3:
      m = std::make_unique<v1::ScaleRequest>();
      break;
    case 4:
      m = std::make_unique<v1::TimeWarpRequest>();
      break;
    case 5:
      m = std::make_unique<v1::ResetRequest>();
      break;
    case 6:
      m = std::make_unique<v1::PlaybackRequest>();
      break;
    case 7:
      m = std::make_unique<v1::MotionRequest>();
      break;
    case 8:
      m = std::make_unique<v1::MotionFrame>();
      break;
    case 9:
      m = std::make_unique<v1::ControlState>();
      break;
    default:
      m = std::make_unique<v1::Node>();
      break;
  }
  if (!m->ParseFromArray(data, static_cast<int>(size))) return 0;
  if (kind <= 6) {
    const mhg::wire::DecodedCommand d = mhg::wire::decodeCommand(*m);
    const auto* c = std::get_if<mhg::Command>(&d);
    if (c && mhg::validate(*c, nullptr).empty()) {
      std::unique_ptr<google::protobuf::Message> again(m->New());
      mhg::wire::encodeCommand(*c, again.get());
      const mhg::wire::DecodedCommand back = mhg::wire::decodeCommand(*again);
      const auto* b = std::get_if<mhg::Command>(&back);
      if (!b || mhg::commandText(*b) != mhg::commandText(*c)) __builtin_trap();
    }
  } else if (kind == 8) {
    const auto& msg = static_cast<const v1::MotionFrame&>(*m);
    mhg::MotionFrame f;
    if (mhg::wire::decodeFrame(msg, &f) && f.nodes.size() != msg.node_count()) __builtin_trap();
    // Compact frames against anchors of the size they claim (bounded, as a client's scene is).
    if (msg.node_count() <= 4096) {
      const std::vector<mhg::Vec3> anchors(msg.node_count(), mhg::Vec3(0.5, -1.0, 2.0));
      // Compact rotations are unit by construction (float ones are whatever the peer sent).
      auto checkDecoded = [&](const mhg::MotionFrame& d) {
        if (d.nodes.size() != msg.node_count()) __builtin_trap();
        if (!msg.compact().empty() || !msg.compact_delta().empty())
          for (const mhg::NodeFrame& n : d.nodes)
            if (!std::isfinite(n.global.t.norm()) || std::abs(n.global.q.norm() - 1.0) > 1e-9) __builtin_trap();
      };
      if (mhg::wire::decodeFrame(msg, anchors, &f)) checkDecoded(f);
      if (!msg.compact_delta().empty() && msg.base_frame_id() != 0) {
        mhg::MotionFrame rest;
        rest.nodes.resize(anchors.size());
        const mhg::wire::delta::Grid grid = mhg::wire::delta::gridFor(mhg::Vec3(-1, -1, -1), mhg::Vec3(1, 1, 1));
        v1::MotionFrame key;
        mhg::wire::encodeDeltaFrame(rest, false, grid, mhg::wire::delta::quantise(rest, anchors, grid), nullptr, &key);
        mhg::wire::FrameDecoder decoder(anchors);
        std::string error;
        // The frames it names, as key frames: its prior (if any), then its base.
        if (msg.prior_frame_id() != 0) {
          key.set_frame_id(msg.prior_frame_id());
          if (!decoder.decode(key, &f, &error)) __builtin_trap();
        }
        key.set_frame_id(msg.base_frame_id());
        if (!decoder.decode(key, &f, &error)) __builtin_trap();
        if (decoder.decode(msg, &f, &error)) checkDecoded(f);
      }
    }
  } else if (kind == 9) {
    (void)mhg::wire::decodeState(static_cast<const v1::ControlState&>(*m), 0.0);
  } else if (kind == 10) {
    try {
      (void)mhg::wire::fromProto(static_cast<const v1::Node&>(*m));
    } catch (const std::invalid_argument&) {
    }
  }
  return 0;
}
