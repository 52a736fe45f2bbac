#include "requests.h"

#include "mhg/net/wire.h"

namespace mhg::server {

Parsed parse(const v1::SelectRequest& r) { return SelectCommand{r.client(), r.layer(), r.node()}; }

Parsed parse(const v1::FreezeRequest& r) {
  switch (r.mode()) {
    case v1::FREEZE_MODE_NONE: return FreezeCommand{r.node(), FreezeMode::None};
    case v1::FREEZE_MODE_REST: return FreezeCommand{r.node(), FreezeMode::Rest};
    case v1::FREEZE_MODE_HOLD: return FreezeCommand{r.node(), FreezeMode::Hold};
    default: return std::string("freeze mode must be none, rest or hold");
  }
}

Parsed parse(const v1::OffsetRequest& r) {
  if (!r.has_rot() && !r.has_pivot() && !r.has_trans()) return std::string("offset needs rot, pivot or trans");
  OffsetCommand c;
  c.node = r.node();
  if (r.has_rot()) c.rot = wire::fromProto(r.rot());
  if (r.has_pivot()) c.pivot = wire::fromProto(r.pivot());
  if (r.has_trans()) c.trans = wire::fromProto(r.trans());
  return c;
}

Parsed parse(const v1::ScaleRequest& r) {
  if (!r.has_rot() && !r.has_trans()) return std::string("scale needs rot or trans");
  ScaleCommand c;
  c.node = r.node();
  if (r.has_rot()) c.rot = r.rot();
  if (r.has_trans()) c.trans = r.trans();
  return c;
}

Parsed parse(const v1::TimeWarpRequest& r) {
  if (!r.has_speed() && !r.has_delay() && !r.has_hold() && !r.release_hold())
    return std::string("time-warp needs speed, delay, hold or release_hold");
  TimeWarpCommand c;
  c.node = r.node();
  if (r.has_speed()) c.speed = r.speed();
  if (r.has_delay()) c.delay = r.delay();
  if (r.has_hold()) c.hold = r.hold();
  c.releaseHold = r.release_hold();
  return c;
}

Parsed parse(const v1::ResetRequest& r) { return ResetCommand{r.has_node() ? r.node() : -1}; }

Parsed parse(const v1::PlaybackRequest& r) {
  using K = PlaybackCommand::Kind;
  switch (r.action_case()) {
    case v1::PlaybackRequest::kPlay: return PlaybackCommand{K::Play, 0.0};
    case v1::PlaybackRequest::kPause: return PlaybackCommand{K::Pause, 0.0};
    case v1::PlaybackRequest::kSeek: return PlaybackCommand{K::Seek, r.seek()};
    case v1::PlaybackRequest::kSpeed: return PlaybackCommand{K::Speed, r.speed()};
    case v1::PlaybackRequest::kLoop: return PlaybackCommand{K::Loop, r.loop() ? 1.0 : 0.0};
    default: return std::string("playback needs one of play, pause, seek, speed, loop");
  }
}

}  // namespace mhg::server
