#pragma once
// Client-side calls shared by the session and the command-line tools. Includes gRPC: only for
// the translation units that talk to the server.
#include <grpcpp/grpcpp.h>

#include <functional>
#include <string>

#include "mhg/control/commands.h"
#include "mhg/net/remote_scene.h"
#include "mhg/net/security.h"
#include "mhg/v1/motion.grpc.pb.h"

namespace mhg::net {

// A channel to mhg-server at `address`: TLS when `security` has a CA (with the client
// certificate, when there is one), plain text otherwise, and the token on every call.
std::shared_ptr<grpc::Channel> openChannel(const std::string& address, const ClientSecurity& security,
                                           grpc::ChannelArguments args = {});

// What a failed call says, for a person: a refused TLS handshake or a plain-text client at a
// TLS server (or the reverse) said as such, with the flag to look at; else the status's own
// message, cut to its last clause for connection errors.
std::string describeFailure(const grpc::Status& status, const ClientSecurity& security);

// Waits at most `seconds` for `channel` to connect. On failure *why says why (a refused
// connection, a refused handshake), from one more call that gRPC answers with its reason.
bool waitConnected(const std::shared_ptr<grpc::Channel>& channel, double seconds, const ClientSecurity& security,
                   std::string* why);

// The status code's name as gRPC spells it (UNAUTHENTICATED, RESOURCE_EXHAUSTED, ...).
const char* statusCodeName(grpc::StatusCode code);

// Downloads the hierarchy and all Gaussians; `progress(received, total)` after each block.
// On failure returns the status (a malformed scene is DATA_LOSS with what was wrong).
grpc::Status downloadScene(v1::MotionService::Stub& stub, grpc::ClientContext* context, RemoteScene* out,
                           const std::function<void(size_t, size_t)>& progress = {});

// Sends one command through its RPC; the new state version goes to *version.
grpc::Status sendCommand(v1::MotionService::Stub& stub, grpc::ClientContext* context, const Command& command,
                         uint64_t* version);

}  // namespace mhg::net
