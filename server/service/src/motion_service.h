#pragma once
#include "mhg/v1/motion.grpc.pb.h"
#include "service_context.h"

namespace mhg::server {

// mhg.v1.MotionService on the callback API: no handler blocks.
class MotionService final : public v1::MotionService::CallbackService {
 public:
  explicit MotionService(ServiceContext& ctx) : ctx_(ctx) {}

  grpc::ServerUnaryReactor* GetInfo(grpc::CallbackServerContext*, const v1::InfoRequest*, v1::SceneInfo*) override;
  grpc::ServerUnaryReactor* GetHierarchy(grpc::CallbackServerContext*, const v1::HierarchyRequest*,
                                         v1::Hierarchy*) override;
  grpc::ServerWriteReactor<v1::SceneChunk>* DownloadScene(grpc::CallbackServerContext*,
                                                          const v1::DownloadRequest*) override;
  grpc::ServerBidiReactor<v1::MotionRequest, v1::MotionFrame>* StreamMotion(grpc::CallbackServerContext*) override;
  grpc::ServerUnaryReactor* GetFrame(grpc::CallbackServerContext*, const v1::FrameRequest*, v1::MotionFrame*) override;

  grpc::ServerUnaryReactor* Select(grpc::CallbackServerContext*, const v1::SelectRequest*, v1::CommandReply*) override;
  grpc::ServerUnaryReactor* Freeze(grpc::CallbackServerContext*, const v1::FreezeRequest*, v1::CommandReply*) override;
  grpc::ServerUnaryReactor* Offset(grpc::CallbackServerContext*, const v1::OffsetRequest*, v1::CommandReply*) override;
  grpc::ServerUnaryReactor* Scale(grpc::CallbackServerContext*, const v1::ScaleRequest*, v1::CommandReply*) override;
  grpc::ServerUnaryReactor* TimeWarp(grpc::CallbackServerContext*, const v1::TimeWarpRequest*,
                                     v1::CommandReply*) override;
  grpc::ServerUnaryReactor* Reset(grpc::CallbackServerContext*, const v1::ResetRequest*, v1::CommandReply*) override;
  grpc::ServerUnaryReactor* Playback(grpc::CallbackServerContext*, const v1::PlaybackRequest*,
                                     v1::CommandReply*) override;

  grpc::ServerUnaryReactor* GetState(grpc::CallbackServerContext*, const v1::StateRequest*, v1::ControlState*) override;
  grpc::ServerWriteReactor<v1::ControlState>* WatchState(grpc::CallbackServerContext*, const v1::StateRequest*) override;

 private:
  template <class Request>
  grpc::ServerUnaryReactor* command(grpc::CallbackServerContext* context, const Request& request,
                                    v1::CommandReply* reply);

  ServiceContext& ctx_;
};

}  // namespace mhg::server
