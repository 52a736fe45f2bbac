#pragma once
#include "mhg/v1/motion.grpc.pb.h"
#include "mhg/wire/commands.h"
#include "service_context.h"

namespace mhg::server {

// Base<M1, M2, ...> = M1<M2<...<Service>>>: gRPC's generated mixins, one per method.
template <template <class> class... Mixins>
struct Mixed;
template <>
struct Mixed<> {
  using type = v1::MotionService::Service;
};
template <template <class> class M, template <class> class... Rest>
struct Mixed<M, Rest...> {
  using type = M<typename Mixed<Rest...>::type>;
};

#define MHG_COMMAND_MIXIN(C, Rpc) v1::MotionService::WithCallbackMethod_##Rpc,
// Every method on the callback API, StreamMotion raw (bytes both ways) so that pushed frames
// share one serialisation (see MotionStream). A method missing here would fall back to the
// synchronous API and answer UNIMPLEMENTED.
using MotionServiceBase =
    Mixed<v1::MotionService::WithCallbackMethod_GetInfo, v1::MotionService::WithCallbackMethod_GetHierarchy,
          v1::MotionService::WithCallbackMethod_DownloadScene, v1::MotionService::WithRawCallbackMethod_StreamMotion,
          v1::MotionService::WithCallbackMethod_GetFrame,
          MHG_COMMAND_RPCS(MHG_COMMAND_MIXIN) v1::MotionService::WithCallbackMethod_GetState,
          v1::MotionService::WithCallbackMethod_WatchState>::type;
#undef MHG_COMMAND_MIXIN

// mhg.v1.MotionService on the callback API: no handler blocks.
class MotionService final : public MotionServiceBase {
 public:
  explicit MotionService(ServiceContext& ctx) : ctx_(ctx) {}

  grpc::ServerUnaryReactor* GetInfo(grpc::CallbackServerContext*, const v1::InfoRequest*, v1::SceneInfo*) override;
  grpc::ServerUnaryReactor* GetHierarchy(grpc::CallbackServerContext*, const v1::HierarchyRequest*,
                                         v1::Hierarchy*) override;
  grpc::ServerWriteReactor<v1::SceneChunk>* DownloadScene(grpc::CallbackServerContext*,
                                                          const v1::DownloadRequest*) override;
  grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* StreamMotion(grpc::CallbackServerContext*) override;
  grpc::ServerUnaryReactor* GetFrame(grpc::CallbackServerContext*, const v1::FrameRequest*, v1::MotionFrame*) override;

// One handler per command RPC, each decoding its request through the command table.
#define MHG_COMMAND_HANDLER(C, Rpc)                                                                                 \
  grpc::ServerUnaryReactor* Rpc(grpc::CallbackServerContext* c, const v1::Rpc##Request* r, v1::CommandReply* reply) \
      override {                                                                                                    \
    return command(c, *r, reply);                                                                                   \
  }
  MHG_COMMAND_RPCS(MHG_COMMAND_HANDLER)
#undef MHG_COMMAND_HANDLER

  grpc::ServerUnaryReactor* GetState(grpc::CallbackServerContext*, const v1::StateRequest*, v1::ControlState*) override;
  grpc::ServerWriteReactor<v1::ControlState>* WatchState(grpc::CallbackServerContext*,
                                                         const v1::StateRequest*) override;

 private:
  grpc::ServerUnaryReactor* command(grpc::CallbackServerContext* context, const google::protobuf::Message& request,
                                    v1::CommandReply* reply);

  ServiceContext& ctx_;
};

}  // namespace mhg::server
