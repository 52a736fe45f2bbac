#pragma once
// What mhg-ctl asks the server and prints (info, nodes, state, frames), and sending one
// command; each a function over one connected stub.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "mhg/control/commands.h"
#include "mhg/net/security.h"
#include "mhg/v1/motion.grpc.pb.h"

namespace mhg::ctl {

struct Context {
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::MotionService::Stub> stub;
  net::ClientSecurity security;  // for saying what a failed handshake means
  double timeout = 5.0;          // seconds per call
  bool json = false;
};

// Thrown with the text to print on stderr; main turns it into a non-zero exit.
struct Failure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void printInfo(Context& c);
// gRPC's health service: prints SERVING and returns, else throws naming the status (for
// readiness probes and scripts; health needs no token).
void checkHealth(Context& c);
// As a table, JSON, or a Graphviz graph (node colours, edge types) when `dot` is set.
void printNodes(Context& c, bool dot);
void printState(Context& c);
// All nodes, or only `node` when it is not -1.
void printFrame(Context& c, const double* time, int node);
void watch(Context& c, double seconds, double rate);

// A mutating command: send, then print the new version.
void send(Context& c, const Command& command);

}  // namespace mhg::ctl
