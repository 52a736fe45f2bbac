#include "mhg/net/rpc.h"

#include <stdexcept>
#include <type_traits>

#include "mhg/wire/commands.h"
#include "mhg/wire/convert.h"

namespace mhg::net {

grpc::Status downloadScene(v1::MotionService::Stub& stub, grpc::ClientContext* context, RemoteScene* out,
                           const std::function<void(size_t, size_t)>& progress) {
  auto reader = stub.DownloadScene(context, v1::DownloadRequest());
  v1::SceneChunk chunk;
  if (!reader->Read(&chunk)) {
    const grpc::Status s = reader->Finish();
    return s.ok() ? grpc::Status(grpc::StatusCode::DATA_LOSS, "the server sent no scene") : s;
  }
  if (!chunk.has_hierarchy()) {
    context->TryCancel();
    return {grpc::StatusCode::DATA_LOSS, "the scene download did not start with the hierarchy"};
  }
  const v1::Hierarchy& h = chunk.hierarchy();
  const v1::SceneInfo& info = h.info();
  RemoteScene scene;
  scene.name = info.name();
  scene.duration = info.duration_s();
  scene.layers = static_cast<int>(info.layers());
  scene.boundsMin = wire::fromProto(info.bounds_min());
  scene.boundsMax = wire::fromProto(info.bounds_max());
  std::vector<MotionNode> nodes;
  try {
    for (const v1::Node& n : h.nodes()) nodes.push_back(wire::fromProto(n));
    scene.tree = MotionTree(std::move(nodes));
    if (const std::string problem = scene.tree.validate(); !problem.empty()) throw std::invalid_argument(problem);
  } catch (const std::exception& e) {
    context->TryCancel();
    return {grpc::StatusCode::DATA_LOSS, std::string("the server sent an invalid hierarchy: ") + e.what()};
  }
  if (info.sh_degree() > 3) {
    context->TryCancel();
    return {grpc::StatusCode::DATA_LOSS, "the server sent SH degree " + std::to_string(info.sh_degree())};
  }
  scene.cloud.resize(info.gaussians(), static_cast<int>(info.sh_degree()));
  size_t received = 0;
  std::string error;
  while (reader->Read(&chunk)) {
    if (!chunk.has_gaussians() || !wire::decodeGaussians(chunk.gaussians(), &scene.cloud, &error)) {
      context->TryCancel();
      return {grpc::StatusCode::DATA_LOSS, error.empty() ? "unexpected chunk in the scene download" : error};
    }
    received += chunk.gaussians().count();
    if (progress) progress(received, scene.cloud.size());
  }
  const grpc::Status s = reader->Finish();
  if (!s.ok()) return s;
  if (received != scene.cloud.size())
    return {grpc::StatusCode::DATA_LOSS, "the download ended after " + std::to_string(received) + " of " +
                                             std::to_string(scene.cloud.size()) + " Gaussians"};
  if (const std::string problem = scene.cloud.validate(); !problem.empty())
    return {grpc::StatusCode::DATA_LOSS, "the server sent invalid Gaussians: " + problem};
  for (int32_t id : scene.cloud.nodeIds)
    if (!scene.tree.contains(id))
      return {grpc::StatusCode::DATA_LOSS, "a Gaussian belongs to node " + std::to_string(id) + ", which the hierarchy lacks"};
  *out = std::move(scene);
  return grpc::Status::OK;
}

grpc::Status sendCommand(v1::MotionService::Stub& stub, grpc::ClientContext* context, const Command& command,
                         uint64_t* version) {
  v1::CommandReply reply;
  const grpc::Status s = std::visit(
      [&](const auto& c) {
        using T = std::decay_t<decltype(c)>;
#define MHG_CALL(C, Rpc)                   \
  if constexpr (std::is_same_v<T, C>) {    \
    v1::Rpc##Request request;              \
    wire::encodeCommand(command, &request); \
    return stub.Rpc(context, request, &reply); \
  } else
        MHG_COMMAND_RPCS(MHG_CALL)
#undef MHG_CALL
        return grpc::Status(grpc::StatusCode::INTERNAL, "a command without an RPC");
      },
      command);
  if (s.ok() && version) *version = reply.version();
  return s;
}

}  // namespace mhg::net
