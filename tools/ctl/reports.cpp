#include "reports.h"

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include "health.grpc.pb.h"
#include "mhg/hierarchy/clock.h"
#include "mhg/hierarchy/dot.h"
#include "mhg/net/rpc.h"
#include "mhg/wire/convert.h"

namespace mhg::ctl {
namespace {
using nlohmann::json;

std::unique_ptr<grpc::ClientContext> callContext(const Context& c) {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() +
                    std::chrono::microseconds(static_cast<int64_t>(c.timeout * 1e6)));
  return ctx;
}

void check(const Context& c, const grpc::Status& s) {
  if (!s.ok())
    throw Failure(std::string(net::statusCodeName(s.error_code())) + ": " + net::describeFailure(s, c.security));
}

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
json vec(const v1::Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

const char* edgeName(v1::EdgeType e) {
  switch (e) {
    case v1::EDGE_TYPE_ROOT:
      return "root";
    case v1::EDGE_TYPE_UC:
      return "uc";
    case v1::EDGE_TYPE_RC:
      return "rc";
    case v1::EDGE_TYPE_NC:
      return "nc";
    default:
      return "?";
  }
}

const char* freezeName(v1::FreezeMode m) {
  switch (m) {
    case v1::FREEZE_MODE_REST:
      return "rest";
    case v1::FREEZE_MODE_HOLD:
      return "hold";
    default:
      return "none";
  }
}

void printVersion(const Context& c, uint64_t version) {
  if (c.json)
    std::cout << json{{"version", version}}.dump() << std::endl;
  else
    std::cout << "version " << version << std::endl;
}

}  // namespace

void printInfo(Context& c) {
  v1::SceneInfo info;
  auto ctx = callContext(c);
  check(c, c.stub->GetInfo(ctx.get(), v1::InfoRequest(), &info));
  const json j = {{"name", info.name()},
                  {"gaussians", info.gaussians()},
                  {"nodes", info.nodes()},
                  {"layers", info.layers()},
                  {"version", info.version()},
                  {"time", info.time()},
                  {"duration_s", info.duration_s()},
                  {"sh_degree", info.sh_degree()}};
  if (c.json) {
    std::cout << j.dump() << std::endl;
    return;
  }
  std::printf(
      "scene %s: %llu Gaussians (SH degree %u), %u nodes in %u layers\nstate version %llu, time %.4f of %.2f s\n",
      info.name().c_str(), static_cast<unsigned long long>(info.gaussians()), info.sh_degree(), info.nodes(),
      info.layers(), static_cast<unsigned long long>(info.version()), info.time(), info.duration_s());
}

void checkHealth(Context& c) {
  auto health = grpc::health::v1::Health::NewStub(c.channel);
  grpc::health::v1::HealthCheckResponse r;
  auto ctx = callContext(c);
  check(c, health->Check(ctx.get(), grpc::health::v1::HealthCheckRequest(), &r));
  const std::string status = grpc::health::v1::HealthCheckResponse::ServingStatus_Name(r.status());
  if (c.json)
    std::cout << json{{"status", status}}.dump() << std::endl;
  else
    std::printf("%s\n", status.c_str());
  if (r.status() != grpc::health::v1::HealthCheckResponse::SERVING) throw Failure("the server is " + status);
}

void printDot(const v1::Hierarchy& h) {
  std::vector<MotionNode> nodes;
  for (const v1::Node& n : h.nodes()) nodes.push_back(wire::fromProto(n));
  const MotionTree tree(std::move(nodes));
  if (const std::string problem = tree.validate(); !problem.empty())
    throw Failure("the server sent a malformed hierarchy: " + problem);
  std::fputs(toDot(tree, h.info().name()).c_str(), stdout);
}

void printNodes(Context& c, bool dot) {
  v1::Hierarchy h;
  auto ctx = callContext(c);
  check(c, c.stub->GetHierarchy(ctx.get(), v1::HierarchyRequest(), &h));
  if (dot) {
    printDot(h);
    return;
  }
  json nodes = json::array();
  for (const v1::Node& n : h.nodes())
    nodes.push_back({{"id", n.id()},
                     {"parent", n.parent()},
                     {"layer", n.layer()},
                     {"edge", edgeName(n.edge())},
                     {"name", n.name()},
                     {"gaussians", n.gaussians()},
                     {"color", n.color()},
                     {"canonical_center", vec(n.canonical_center())},
                     {"anchor", vec(n.anchor())}});
  if (c.json) {
    std::cout << json{{"nodes", nodes}}.dump() << std::endl;
    return;
  }
  std::printf("%4s %6s %5s %4s %9s  %s\n", "id", "parent", "layer", "edge", "gaussians", "name");
  for (const v1::Node& n : h.nodes())
    std::printf("%4d %6d %5d %4s %9llu  %s%s\n", n.id(), n.parent(), n.layer(), edgeName(n.edge()),
                static_cast<unsigned long long>(n.gaussians()), std::string(2 * n.layer(), ' ').c_str(),
                n.name().c_str());
}

void printState(Context& c) {
  v1::ControlState s;
  auto ctx = callContext(c);
  check(c, c.stub->GetState(ctx.get(), v1::StateRequest(), &s));
  json nodes = json::array();
  for (const v1::NodeControl& n : s.nodes()) {
    json j = {
        {"id", n.node()},
        {"freeze", freezeName(n.freeze())},
        {"offset", {{"rot", vec(n.offset_rot())}, {"pivot", vec(n.offset_pivot())}, {"trans", vec(n.offset_trans())}}},
        {"scale", {{"rot", n.scale_rot()}, {"trans", n.scale_trans()}}},
        {"timewarp", {{"speed", n.speed()}, {"delay", n.delay()}, {"hold", nullptr}}},
        {"edited_by", n.edited_by()}};
    if (n.has_hold()) j["timewarp"]["hold"] = n.hold();
    nodes.push_back(j);
  }
  json selections = json::array();
  for (const v1::Selection& sel : s.selections())
    selections.push_back({{"client", sel.client()}, {"layer", sel.layer()}, {"node", sel.node()}});
  const json j = {{"version", s.version()},
                  {"playback",
                   {{"playing", s.playback().playing()},
                    {"speed", s.playback().speed()},
                    {"loop", s.playback().loop()},
                    {"time", s.playback().time()},
                    {"edited_by", s.playback().edited_by()}}},
                  {"selections", selections},
                  {"nodes", nodes}};
  if (c.json) {
    std::cout << j.dump() << std::endl;
    return;
  }
  std::printf("version %llu; %s at speed %g (%s), time %.4f%s\n", static_cast<unsigned long long>(s.version()),
              s.playback().playing() ? "playing" : "paused", s.playback().speed(),
              s.playback().loop() ? "loop" : "once", s.playback().time(),
              s.playback().edited_by().empty() ? "" : (", set by " + s.playback().edited_by()).c_str());
  for (const v1::Selection& sel : s.selections())
    std::printf("selection of %s: layer %d, node %d\n", sel.client().c_str(), sel.layer(), sel.node());
  bool any = false;
  for (const json& n : nodes) {
    const bool edited = n["freeze"] != "none" || n["offset"]["rot"] != json::array({0, 0, 0}) ||
                        n["offset"]["pivot"] != json::array({0, 0, 0}) ||
                        n["offset"]["trans"] != json::array({0, 0, 0}) || n["scale"]["rot"] != 1.0 ||
                        n["scale"]["trans"] != 1.0 || n["timewarp"]["speed"] != 1.0 || n["timewarp"]["delay"] != 0.0 ||
                        !n["timewarp"]["hold"].is_null();
    if (!edited) continue;
    any = true;
    const std::string by = n["edited_by"];
    json shown = n;
    shown.erase("edited_by");
    std::cout << "node " << n["id"] << (by.empty() ? "" : " (edited by " + by + ")") << ": " << shown.dump() << "\n";
  }
  if (!any) std::cout << "no node is edited\n";
}

void printFrame(Context& c, const double* time, int only) {
  v1::FrameRequest r;
  if (time) r.set_time(*time);
  r.set_include_local(true);
  v1::MotionFrame f;
  auto ctx = callContext(c);
  check(c, c.stub->GetFrame(ctx.get(), r, &f));
  MotionFrame frame;
  if (!wire::decodeFrame(f, &frame)) throw Failure("the server sent a malformed frame");
  if (only >= static_cast<int>(frame.nodes.size()))
    throw Failure("INVALID_ARGUMENT: unknown node " + std::to_string(only) + " (the scene has nodes 0.." +
                  std::to_string(frame.nodes.size() - 1) + ")");
  json nodes = json::array();
  for (size_t i = 0; i < frame.nodes.size(); ++i) {
    if (only >= 0 && static_cast<int>(i) != only) continue;
    const NodeFrame& n = frame.nodes[i];
    const Quat& q = n.global.q;
    const Quat& lq = n.local.R;
    nodes.push_back(
        {{"id", i},
         {"global", {{"q", {q.w(), q.x(), q.y(), q.z()}}, {"t", vec(n.global.t)}}},
         {"local", {{"q", {lq.w(), lq.x(), lq.y(), lq.z()}}, {"p", vec(n.local.P)}, {"t", vec(n.local.T)}}}});
  }
  const json j = {{"time", frame.time}, {"version", frame.version}, {"nodes", nodes}};
  if (c.json) {
    std::cout << j.dump() << std::endl;
    return;
  }
  std::printf("time %.4f, version %llu\n", frame.time, static_cast<unsigned long long>(frame.version));
  for (const json& n : nodes)
    std::cout << "  node " << n["id"] << " global " << n["global"].dump() << " local " << n["local"].dump() << "\n";
}

void watch(Context& c, double seconds, double rate) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() +
                   std::chrono::microseconds(static_cast<int64_t>((seconds + c.timeout) * 1e6)));
  auto stream = c.stub->StreamMotion(&ctx);
  v1::MotionRequest req;
  req.mutable_subscribe()->set_rate_hz(rate);
  if (!stream->Write(req)) {
    check(c, stream->Finish());
    throw Failure("UNAVAILABLE: the motion stream closed at once");
  }
  const auto end = std::chrono::steady_clock::now() + std::chrono::microseconds(static_cast<int64_t>(seconds * 1e6));
  v1::MotionFrame f;
  uint64_t frames = 0;
  double latencySum = 0.0;
  while (std::chrono::steady_clock::now() < end && stream->Read(&f)) {
    const double latencyMs = (wallMicros() - f.server_time_us()) / 1000.0;
    ++frames;
    latencySum += latencyMs;
    if (c.json)
      std::cout << json{{"seq", f.seq()}, {"time", f.time()}, {"version", f.version()}, {"latency", latencyMs}}.dump()
                << "\n";
    else
      std::printf("seq %llu  time %.4f  version %llu  latency %.3f ms\n", static_cast<unsigned long long>(f.seq()),
                  f.time(), static_cast<unsigned long long>(f.version()), latencyMs);
  }
  std::cout.flush();
  stream->WritesDone();
  ctx.TryCancel();
  const grpc::Status s = stream->Finish();
  if (!s.ok() && s.error_code() != grpc::StatusCode::CANCELLED && s.error_code() != grpc::StatusCode::DEADLINE_EXCEEDED)
    check(c, s);
  if (!c.json)
    std::fprintf(stderr, "%llu frames in %.1f s (%.1f Hz), mean latency %.3f ms\n",
                 static_cast<unsigned long long>(frames), seconds, frames / seconds,
                 frames ? latencySum / frames : 0.0);
}

void send(Context& c, const Command& command) {
  uint64_t version = 0;
  auto ctx = callContext(c);
  check(c, net::sendCommand(*c.stub, ctx.get(), command, &version));
  printVersion(c, version);
}

}  // namespace mhg::ctl
