#include "motion_service.h"

#include <cmath>

#include "mhg/wire/convert.h"
#include "streams.h"

namespace mhg::server {
namespace {

grpc::ServerUnaryReactor* finish(grpc::CallbackServerContext* context, const grpc::Status& status) {
  grpc::ServerUnaryReactor* r = context->DefaultReactor();
  r->Finish(status);
  return r;
}

// The role a command needs: an editor's, but resetting every node is an admin's.
auth::Role commandRole(const Command& command) {
  const auto* reset = std::get_if<ResetCommand>(&command);
  return reset && reset->node == -1 ? auth::Role::Admin : auth::Role::Editor;
}

grpc::Status invalid(const std::string& message) { return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, message); }

// Keeps each scene block well under gRPC's default 4 MB message limit.
constexpr size_t kDefaultBlock = 8192;
constexpr size_t kMaxBlockBytes = 3u << 20;

}  // namespace

grpc::ServerUnaryReactor* MotionService::command(grpc::CallbackServerContext* context,
                                                 const google::protobuf::Message& request, v1::CommandReply* reply) {
  const wire::DecodedCommand decoded = wire::decodeCommand(request);
  std::string rpc = request.GetDescriptor()->name();
  rpc = rpc.substr(0, rpc.rfind("Request"));
  const bool parsed = std::holds_alternative<Command>(decoded);
  const auto admitted =
      ctx_.gate.admit(*context, parsed ? commandRole(std::get<Command>(decoded)) : auth::Role::Editor, rpc.c_str());
  if (!admitted.status.ok()) {
    if (ctx_.log) ctx_.log("refused " + rpc + " from " + context->peer() + ": " + admitted.status.error_message());
    return finish(context, admitted.status);
  }
  if (const grpc::Status limited = ctx_.limits.command(admitted.who.name, steadySeconds()); !limited.ok()) {
    if (ctx_.log) ctx_.log("refused " + rpc + " from " + context->peer() + ": " + limited.error_message());
    return finish(context, limited);
  }
  const CommandResult result = parsed ? ctx_.controller.apply(std::get<Command>(decoded), admitted.who.name)
                                      : CommandResult{false, 0, std::get<std::string>(decoded)};
  if (!result.ok) {
    if (ctx_.log)
      ctx_.log("rejected " + request.GetDescriptor()->name() + " from " + context->peer() + ": " + result.error);
    return finish(context, invalid(result.error));
  }
  reply->set_version(result.version);
  return finish(context, grpc::Status::OK);
}

grpc::ServerUnaryReactor* MotionService::GetInfo(grpc::CallbackServerContext* c, const v1::InfoRequest*,
                                                 v1::SceneInfo* info) {
  if (const auto a = ctx_.gate.admit(*c, auth::Role::Viewer, "GetInfo"); !a.status.ok()) return finish(c, a.status);
  fillInfo(ctx_, info);
  return finish(c, grpc::Status::OK);
}

grpc::ServerUnaryReactor* MotionService::GetHierarchy(grpc::CallbackServerContext* c, const v1::HierarchyRequest*,
                                                      v1::Hierarchy* h) {
  if (const auto a = ctx_.gate.admit(*c, auth::Role::Viewer, "GetHierarchy"); !a.status.ok())
    return finish(c, a.status);
  fillInfo(ctx_, h->mutable_info());
  for (const MotionNode& n : ctx_.model.bundle.tree.nodes()) *h->add_nodes() = wire::toProto(n);
  return finish(c, grpc::Status::OK);
}

grpc::ServerWriteReactor<v1::SceneChunk>* MotionService::DownloadScene(grpc::CallbackServerContext* c,
                                                                       const v1::DownloadRequest* r) {
  const auto a = ctx_.gate.admit(*c, auth::Role::Viewer, "DownloadScene");
  if (!a.status.ok()) return new Refused<grpc::ServerWriteReactor<v1::SceneChunk>>(a.status);
  if (const grpc::Status held = ctx_.limits.openStream(a.who.name); !held.ok())
    return new Refused<grpc::ServerWriteReactor<v1::SceneChunk>>(held);
  const GaussianCloud& cloud = ctx_.model.bundle.cloud;
  const size_t bytesPer = sizeof(float) * (14 + cloud.restPerGaussian()) + sizeof(int32_t);
  size_t block = r->max_block_gaussians() ? r->max_block_gaussians() : kDefaultBlock;
  block = std::max<size_t>(1, std::min(block, kMaxBlockBytes / bytesPer));
  return new SceneDownload(ctx_, block, a.who.name);
}

grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* MotionService::StreamMotion(
    grpc::CallbackServerContext* context) {
  const auto a = ctx_.gate.admit(*context, auth::Role::Viewer, "StreamMotion");
  using Reactor = RawBidiReactor;
  if (!a.status.ok()) return new Refused<Reactor>(a.status);
  if (const grpc::Status held = ctx_.limits.openStream(a.who.name); !held.ok()) return new Refused<Reactor>(held);
  return new MotionStream(ctx_, context->peer(), a);
}

grpc::ServerUnaryReactor* MotionService::GetFrame(grpc::CallbackServerContext* c, const v1::FrameRequest* r,
                                                  v1::MotionFrame* out) {
  if (const auto a = ctx_.gate.admit(*c, auth::Role::Viewer, "GetFrame"); !a.status.ok()) return finish(c, a.status);
  MotionFrame frame;
  if (r->has_time()) {
    if (!std::isfinite(r->time()) || r->time() < 0.0 || r->time() > 1.0)
      return finish(c, invalid("frame time " + std::to_string(r->time()) + " is outside [0, 1]"));
    ctx_.controller.frame(r->time(), &frame);
  } else {
    ctx_.controller.frameNow(&frame);
  }
  wire::encodeFrame(frame, wire::frameFormat(r->encoding(), r->include_local()), ctx_.scheduler.anchors(), out);
  out->set_server_time_us(wallMicros());
  return finish(c, grpc::Status::OK);
}

grpc::ServerUnaryReactor* MotionService::GetState(grpc::CallbackServerContext* c, const v1::StateRequest*,
                                                  v1::ControlState* out) {
  if (const auto a = ctx_.gate.admit(*c, auth::Role::Viewer, "GetState"); !a.status.ok()) return finish(c, a.status);
  const auto state = ctx_.controller.state();
  wire::encodeState(*state, ctx_.controller.sceneTime(*state), wallMicros(), out);
  return finish(c, grpc::Status::OK);
}

grpc::ServerWriteReactor<v1::ControlState>* MotionService::WatchState(grpc::CallbackServerContext* c,
                                                                      const v1::StateRequest*) {
  const auto a = ctx_.gate.admit(*c, auth::Role::Viewer, "WatchState");
  using Reactor = grpc::ServerWriteReactor<v1::ControlState>;
  if (!a.status.ok()) return new Refused<Reactor>(a.status);
  if (const grpc::Status held = ctx_.limits.openStream(a.who.name); !held.ok()) return new Refused<Reactor>(held);
  return new StateWatch(ctx_, a);
}

}  // namespace mhg::server
