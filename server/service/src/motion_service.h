#pragma once
#include "mhg/v1/motion.grpc.pb.h"
#include "mhg/wire/commands.h"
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

// One handler per command RPC, each decoding its request through the command table.
#define MHG_COMMAND_HANDLER(C, Rpc)                                                              \
  grpc::ServerUnaryReactor* Rpc(grpc::CallbackServerContext* c, const v1::Rpc##Request* r, \
                                v1::CommandReply* reply) override {                          \
    return command(c, *r, reply);                                                            \
  }
  MHG_COMMAND_RPCS(MHG_COMMAND_HANDLER)
#undef MHG_COMMAND_HANDLER

  grpc::ServerUnaryReactor* GetState(grpc::CallbackServerContext*, const v1::StateRequest*, v1::ControlState*) override;
  grpc::ServerWriteReactor<v1::ControlState>* WatchState(grpc::CallbackServerContext*, const v1::StateRequest*) override;

 private:
  grpc::ServerUnaryReactor* command(grpc::CallbackServerContext* context, const google::protobuf::Message& request,
                                    v1::CommandReply* reply);

  ServiceContext& ctx_;
};

}  // namespace mhg::server
