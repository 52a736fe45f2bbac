#pragma once
// Client-side calls shared by the session and the command-line tools. Includes gRPC: only for
// the translation units that talk to the server.
#include <grpcpp/grpcpp.h>

#include <functional>
#include <string>

#include "mhg/control/commands.h"
#include "mhg/net/remote_scene.h"
#include "mhg/v1/motion.grpc.pb.h"

namespace mhg::net {

// Downloads the hierarchy and all Gaussians; `progress(received, total)` after each block.
// On failure returns the status (a malformed scene is DATA_LOSS with what was wrong).
grpc::Status downloadScene(v1::MotionService::Stub& stub, grpc::ClientContext* context, RemoteScene* out,
                           const std::function<void(size_t, size_t)>& progress = {});

// Sends one command through its RPC; the new state version goes to *version.
grpc::Status sendCommand(v1::MotionService::Stub& stub, grpc::ClientContext* context, const Command& command,
                         uint64_t* version);

}  // namespace mhg::net
