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

grpc::Status invalid(const std::string& message) {
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, message);
}

// Keeps each scene block well under gRPC's default 4 MB message limit.
constexpr size_t kDefaultBlock = 8192;
constexpr size_t kMaxBlockBytes = 3u << 20;

}  // namespace

grpc::ServerUnaryReactor* MotionService::command(grpc::CallbackServerContext* context,
                                                 const google::protobuf::Message& request, v1::CommandReply* reply) {
  const wire::DecodedCommand decoded = wire::decodeCommand(request);
  const CommandResult result = std::holds_alternative<Command>(decoded)
                                   ? ctx_.controller.apply(std::get<Command>(decoded))
                                   : CommandResult{false, 0, std::get<std::string>(decoded)};
  if (!result.ok) {
    if (ctx_.log) ctx_.log("rejected " + request.GetDescriptor()->name() + " from " + context->peer() + ": " + result.error);
    return finish(context, invalid(result.error));
  }
  reply->set_version(result.version);
  return finish(context, grpc::Status::OK);
}

grpc::ServerUnaryReactor* MotionService::GetInfo(grpc::CallbackServerContext* c, const v1::InfoRequest*,
                                                 v1::SceneInfo* info) {
  fillInfo(ctx_, info);
  return finish(c, grpc::Status::OK);
}

grpc::ServerUnaryReactor* MotionService::GetHierarchy(grpc::CallbackServerContext* c, const v1::HierarchyRequest*,
                                                      v1::Hierarchy* h) {
  fillInfo(ctx_, h->mutable_info());
  for (const MotionNode& n : ctx_.model.bundle.tree.nodes()) *h->add_nodes() = wire::toProto(n);
  return finish(c, grpc::Status::OK);
}

grpc::ServerWriteReactor<v1::SceneChunk>* MotionService::DownloadScene(grpc::CallbackServerContext*,
                                                                       const v1::DownloadRequest* r) {
  const GaussianCloud& cloud = ctx_.model.bundle.cloud;
  const size_t bytesPer = sizeof(float) * (14 + cloud.restPerGaussian()) + sizeof(int32_t);
  size_t block = r->max_block_gaussians() ? r->max_block_gaussians() : kDefaultBlock;
  block = std::max<size_t>(1, std::min(block, kMaxBlockBytes / bytesPer));
  return new SceneDownload(ctx_, block);
}

grpc::ServerBidiReactor<v1::MotionRequest, v1::MotionFrame>* MotionService::StreamMotion(
    grpc::CallbackServerContext* context) {
  return new MotionStream(ctx_, context->peer());
}

grpc::ServerUnaryReactor* MotionService::GetFrame(grpc::CallbackServerContext* c, const v1::FrameRequest* r,
                                                  v1::MotionFrame* out) {
  MotionFrame frame;
  if (r->has_time()) {
    if (!std::isfinite(r->time()) || r->time() < 0.0 || r->time() > 1.0)
      return finish(c, invalid("frame time " + std::to_string(r->time()) + " is outside [0, 1]"));
    ctx_.controller.frame(r->time(), &frame);
  } else {
    ctx_.controller.frameNow(&frame);
  }
  wire::encodeFrame(frame, r->include_local(), out);
  out->set_server_time_us(wallMicros());
  return finish(c, grpc::Status::OK);
}

grpc::ServerUnaryReactor* MotionService::GetState(grpc::CallbackServerContext* c, const v1::StateRequest*,
                                                  v1::ControlState* out) {
  const auto state = ctx_.controller.state();
  wire::encodeState(*state, ctx_.controller.sceneTime(*state), wallMicros(), out);
  return finish(c, grpc::Status::OK);
}

grpc::ServerWriteReactor<v1::ControlState>* MotionService::WatchState(grpc::CallbackServerContext*,
                                                                      const v1::StateRequest*) {
  return new StateWatch(ctx_);
}

}  // namespace mhg::server
