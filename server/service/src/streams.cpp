#include "streams.h"

#include <cmath>

#include "mhg/wire/convert.h"

namespace mhg::server {

void fillInfo(const ServiceContext& ctx, v1::SceneInfo* info) {
  const ModelBundle& b = ctx.model.bundle;
  const auto state = ctx.controller.state();
  info->set_name(b.sceneName);
  info->set_gaussians(b.cloud.size());
  info->set_nodes(b.tree.size());
  info->set_layers(b.tree.layerCount());
  info->set_version(state->version);
  info->set_time(ctx.controller.sceneTime(*state));
  info->set_server_time_us(wallMicros());
  info->set_duration_s(b.duration);
  info->set_sh_degree(b.cloud.shDegree);
  *info->mutable_bounds_min() = wire::toProto(b.boundsMin);
  *info->mutable_bounds_max() = wire::toProto(b.boundsMax);
}

// ---- StreamMotion ----

MotionStream::MotionStream(ServiceContext& ctx, std::string peer, const Gatekeeper::Admission& admitted)
    : ctx_(ctx), peer_(std::move(peer)), client_(admitted.who.name) {
  ctx_.gate.watch(this, admitted, auth::Role::Viewer);
  if (ctx_.log) ctx_.log("motion stream opened by " + peer_);
  StartRead(&request_);
}

void MotionStream::pushFrame(RoundFrame& frame) {
  const wire::FrameFormat format =
      wire::frameFormat(static_cast<v1::FrameEncoding>(encoding_.load()), includeLocal_.load());
  offerTagged(
      [&](grpc::ByteBuffer* m, const Preceding& p) { *m = frame.message(format, ++seq_, p.last, p.beforeLast); },
      frame.id());
}

void MotionStream::OnReadDone(bool ok) {
  if (!ok) {
    // The client half-closed (no more requests) or went away. A subscriber keeps its
    // frames until it cancels; a stream with nothing to push is over.
    if (!subscribed_) finishWhenIdle(grpc::Status::OK);
    return;
  }
  v1::MotionRequest request;
  if (!grpc::SerializationTraits<v1::MotionRequest>::Deserialize(&request_, &request).ok())
    return reject("motion request is not a mhg.v1.MotionRequest message");
  handle(request);
}

void MotionStream::handle(const v1::MotionRequest& request) {
  if (request.has_subscribe()) {
    const v1::Subscribe& s = request.subscribe();
    const double rate = s.rate_hz();
    if (!std::isfinite(rate) || rate < 0.0 || rate > 1000.0)
      return reject("subscribe rate_hz " + std::to_string(rate) + " is outside [0, 1000]");
    const wire::FrameFormat format = wire::frameFormat(s.encoding(), s.include_local());
    encoding_ = format.encoding;
    includeLocal_ = format.includeLocal;
    subscribed_ = rate > 0.0;
    if (ctx_.log)
      ctx_.log(peer_ + " subscribed at " + std::to_string(rate) + " Hz" +
               (format.encoding == v1::FRAME_ENCODING_COMPACT         ? ", compact frames"
                : format.encoding == v1::FRAME_ENCODING_COMPACT_DELTA ? ", delta frames"
                                                                      : ""));
    ctx_.scheduler.set(this, rate);
  } else if (request.has_pull()) {
    const v1::Pull& p = request.pull();
    const double t = p.time();
    if (!std::isfinite(t) || t < 0.0 || t > 1.0) return reject("pull time " + std::to_string(t) + " is outside [0, 1]");
    MotionFrame frame;
    ctx_.controller.frame(t, &frame);
    v1::MotionFrame m;
    wire::encodeFrame(frame, wire::frameFormat(p.encoding(), p.include_local()), ctx_.scheduler.anchors(), &m);
    m.set_server_time_us(wallMicros());
    m.set_request_id(p.request_id());
    offer(
        [&](grpc::ByteBuffer* out) {
          m.set_seq(++seq_);
          *out = serializeFrame(m);
        },
        true);
  } else {
    return reject("motion request needs subscribe or pull");
  }
  StartRead(&request_);
}

void MotionStream::reject(const std::string& message) {
  ctx_.scheduler.remove(this);
  finishWhenIdle(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, message));
}

void MotionStream::OnDone() {
  ctx_.gate.unwatch(this);
  ctx_.limits.closeStream(client_);
  ctx_.scheduler.remove(this);
  if (ctx_.log)
    ctx_.log("motion stream of " + peer_ + " closed: " + std::to_string(seq_) + " frames offered, " +
             std::to_string(dropped()) + " replaced while it was slow");
  delete this;
}

// ---- WatchState ----

StateWatch::StateWatch(ServiceContext& ctx, const Gatekeeper::Admission& admitted)
    : ctx_(ctx), client_(admitted.who.name) {
  ctx_.gate.watch(this, admitted, auth::Role::Viewer);
  ctx_.states.add(this, ctx_.controller.state());
}

void StateWatch::pushState(const std::shared_ptr<const ControlState>& state) {
  offer([&](v1::ControlState* m) { wire::encodeState(*state, ctx_.controller.sceneTime(*state), wallMicros(), m); });
}

void StateWatch::OnDone() {
  ctx_.gate.unwatch(this);
  ctx_.limits.closeStream(client_);
  ctx_.states.remove(this);
  delete this;
}

// ---- DownloadScene ----

SceneDownload::SceneDownload(ServiceContext& ctx, size_t blockGaussians, std::string client)
    : ctx_(ctx), client_(std::move(client)), block_(blockGaussians) {
  v1::Hierarchy* h = chunk_.mutable_hierarchy();
  fillInfo(ctx_, h->mutable_info());
  for (const MotionNode& n : ctx_.model.bundle.tree.nodes()) *h->add_nodes() = wire::toProto(n);
  StartWrite(&chunk_);
}

void SceneDownload::OnWriteDone(bool ok) {
  if (!ok) {
    Finish(grpc::Status(grpc::StatusCode::CANCELLED, "client went away during the download"));
    return;
  }
  next();
}

void SceneDownload::OnDone() {
  ctx_.limits.closeStream(client_);
  delete this;
}

void SceneDownload::next() {
  const GaussianCloud& cloud = ctx_.model.bundle.cloud;
  if (sent_ >= cloud.size()) {
    Finish(grpc::Status::OK);
    return;
  }
  const size_t count = std::min(block_, cloud.size() - sent_);
  chunk_.Clear();
  wire::encodeGaussians(cloud, sent_, count, chunk_.mutable_gaussians());
  sent_ += count;
  StartWrite(&chunk_);
}

}  // namespace mhg::server
