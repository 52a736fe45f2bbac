#include "mhg/net/rpc.h"

#include <stdexcept>
#include <type_traits>

#include "mhg/net/wire.h"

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

namespace {

v1::SelectRequest request(const SelectCommand& c) {
  v1::SelectRequest r;
  r.set_client(c.client);
  r.set_layer(c.layer);
  r.set_node(c.node);
  return r;
}
v1::FreezeRequest request(const FreezeCommand& c) {
  v1::FreezeRequest r;
  r.set_node(c.node);
  r.set_mode(wire::toProto(c.mode));
  return r;
}
v1::OffsetRequest request(const OffsetCommand& c) {
  v1::OffsetRequest r;
  r.set_node(c.node);
  if (c.rot) *r.mutable_rot() = wire::toProto(*c.rot);
  if (c.pivot) *r.mutable_pivot() = wire::toProto(*c.pivot);
  if (c.trans) *r.mutable_trans() = wire::toProto(*c.trans);
  return r;
}
v1::ScaleRequest request(const ScaleCommand& c) {
  v1::ScaleRequest r;
  r.set_node(c.node);
  if (c.rot) r.set_rot(*c.rot);
  if (c.trans) r.set_trans(*c.trans);
  return r;
}
v1::TimeWarpRequest request(const TimeWarpCommand& c) {
  v1::TimeWarpRequest r;
  r.set_node(c.node);
  if (c.speed) r.set_speed(*c.speed);
  if (c.delay) r.set_delay(*c.delay);
  if (c.hold) r.set_hold(*c.hold);
  r.set_release_hold(c.releaseHold);
  return r;
}
v1::ResetRequest request(const ResetCommand& c) {
  v1::ResetRequest r;
  if (c.node >= 0) r.set_node(c.node);
  return r;
}
v1::PlaybackRequest request(const PlaybackCommand& c) {
  v1::PlaybackRequest r;
  using K = PlaybackCommand::Kind;
  switch (c.kind) {
    case K::Play: r.set_play(true); break;
    case K::Pause: r.set_pause(true); break;
    case K::Seek: r.set_seek(c.value); break;
    case K::Speed: r.set_speed(c.value); break;
    case K::Loop: r.set_loop(c.value != 0.0); break;
  }
  return r;
}

}  // namespace

grpc::Status sendCommand(v1::MotionService::Stub& stub, grpc::ClientContext* context, const Command& command,
                         uint64_t* version) {
  v1::CommandReply reply;
  const grpc::Status s = std::visit(
      [&](const auto& c) {
        using T = std::decay_t<decltype(c)>;
        const auto r = request(c);
        if constexpr (std::is_same_v<T, SelectCommand>) return stub.Select(context, r, &reply);
        if constexpr (std::is_same_v<T, FreezeCommand>) return stub.Freeze(context, r, &reply);
        if constexpr (std::is_same_v<T, OffsetCommand>) return stub.Offset(context, r, &reply);
        if constexpr (std::is_same_v<T, ScaleCommand>) return stub.Scale(context, r, &reply);
        if constexpr (std::is_same_v<T, TimeWarpCommand>) return stub.TimeWarp(context, r, &reply);
        if constexpr (std::is_same_v<T, ResetCommand>) return stub.Reset(context, r, &reply);
        if constexpr (std::is_same_v<T, PlaybackCommand>) return stub.Playback(context, r, &reply);
      },
      command);
  if (s.ok() && version) *version = reply.version();
  return s;
}

}  // namespace mhg::net
