// mhg-ctl: drive an mhg-server from the command line (design section 5).
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "commands.h"
#include "mhg/net/wire.h"

namespace {

using mhg::ctl::Failure;

// Numbers are passed on as typed (nan and inf included): the server is the judge of range.
double parseNumber(const std::string& s, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0') throw Failure("bad " + what + " '" + s + "': expected a number");
  return v;
}

mhg::Vec3 parseVec3(const std::string& s, const std::string& what) {
  std::vector<double> parts;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) parts.push_back(parseNumber(item, what));
  if (parts.size() != 3) throw Failure("bad " + what + " '" + s + "': expected x,y,z");
  return {parts[0], parts[1], parts[2]};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mhg-ctl: inspect and edit the motion of a scene served by mhg-server."};
  app.require_subcommand(1);
  std::string server = "127.0.0.1:50051", client = "mhg-ctl";
  mhg::ctl::Context ctx;
  app.add_option("--server", server, "server address HOST:PORT")->capture_default_str();
  app.add_option("--timeout", ctx.timeout, "seconds to wait for the server")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--client", client, "client name under which selections are made")->capture_default_str();
  app.add_flag("--json", ctx.json, "machine-readable output");

  auto json = [&](CLI::App* sub) { sub->add_flag("--json", ctx.json, "machine-readable output"); return sub; };

  json(app.add_subcommand("info", "scene summary"));
  auto* nodes = json(app.add_subcommand("nodes", "the motion hierarchy"));
  bool dot = false;
  nodes->add_flag("--dot", dot, "as a Graphviz graph (mhg-ctl nodes --dot | dot -Tpng -o tree.png)");
  json(app.add_subcommand("state", "the full control state and its version"));
  auto* frame = json(app.add_subcommand("frame", "one frame under the current control state"));
  std::string frameTime;
  frame->add_option("--time", frameTime, "scene time in [0, 1] (default: the playback clock)");
  int frameNode = -1;
  frame->add_option("--node", frameNode, "only this node")->check(CLI::NonNegativeNumber);
  auto* watch = json(app.add_subcommand("watch", "print every frame pushed for a while"));
  double watchSeconds = 2.0, watchRate = 90.0;
  watch->add_option("--seconds", watchSeconds, "how long to watch")->check(CLI::NonNegativeNumber)->capture_default_str();
  watch->add_option("--rate", watchRate, "frames per second to ask for")->capture_default_str();

  auto* select = json(app.add_subcommand("select", "select a layer and a node (per client)"));
  int selLayer = 0, selNode = -1;
  select->add_option("--layer", selLayer, "layer")->required();
  select->add_option("--node", selNode, "node on that layer (-1: none)")->capture_default_str();

  auto* freeze = json(app.add_subcommand("freeze", "freeze a node's local motion"));
  int node = 0;
  std::string mode = "rest";
  freeze->add_option("node", node, "node id")->required();
  freeze->add_option("--mode", mode, "rest (identity) or hold (keep the current value)")
      ->check(CLI::IsMember({"rest", "hold"}))
      ->capture_default_str();
  auto* unfreeze = json(app.add_subcommand("unfreeze", "let a node's network drive it again"));
  unfreeze->add_option("node", node, "node id")->required();

  auto* offset = json(app.add_subcommand("offset", "offset a node's local motion (absolute values)"));
  std::string rot, pivot, trans;
  offset->add_option("node", node, "node id")->required();
  offset->add_option("--rot", rot, "axis-angle rotation x,y,z in radians");
  offset->add_option("--pivot", pivot, "rotation-centre offset x,y,z");
  offset->add_option("--trans", trans, "translation offset x,y,z");

  auto* scale = json(app.add_subcommand("scale", "scale a node's motion magnitude"));
  std::string scaleRot, scaleTrans;
  scale->add_option("node", node, "node id")->required();
  scale->add_option("--rot", scaleRot, "rotation scale (0: none, 1: as learned)");
  scale->add_option("--trans", scaleTrans, "translation scale");

  auto* warp = json(app.add_subcommand("timewarp", "change a node's time: tau = speed (t - delay), or hold"));
  std::string speed, delay, hold;
  bool release = false;
  warp->add_option("node", node, "node id")->required();
  warp->add_option("--speed", speed, "node speed");
  warp->add_option("--delay", delay, "node delay (scene time)");
  warp->add_option("--hold", hold, "fix node time at T in [0, 1]");
  warp->add_flag("--release", release, "stop holding node time");

  auto* reset = json(app.add_subcommand("reset", "reset one node's controls, or every node's"));
  int resetNode = -1;
  reset->add_option("node", resetNode, "node id (default: all)");
  json(app.add_subcommand("play", "play"));
  json(app.add_subcommand("pause", "pause"));
  auto* seek = json(app.add_subcommand("seek", "jump to a scene time"));
  std::string seekTime;
  seek->add_option("time", seekTime, "scene time in [0, 1]")->required();
  auto* playSpeed = json(app.add_subcommand("speed", "playback speed"));
  std::string playSpeedValue;
  playSpeed->add_option("speed", playSpeedValue, "speed (1: real time)")->required();
  json(app.add_subcommand("loop", "loop playback"));
  json(app.add_subcommand("once", "play once and stop at the end"));

  CLI11_PARSE(app, argc, argv);
  const std::string cmd = app.get_subcommands().front()->get_name();
  // The mutating subcommands as the motion model's commands.
  auto mutation = [&]() -> mhg::Command {
    using K = mhg::PlaybackCommand::Kind;
    if (cmd == "select") return mhg::SelectCommand{client, selLayer, selNode};
    if (cmd == "freeze" || cmd == "unfreeze")
      return mhg::FreezeCommand{node, cmd == "unfreeze" ? mhg::FreezeMode::None
                                      : mode == "hold"  ? mhg::FreezeMode::Hold
                                                        : mhg::FreezeMode::Rest};
    if (cmd == "offset") {
      mhg::OffsetCommand c;
      c.node = node;
      if (!rot.empty()) c.rot = parseVec3(rot, "--rot");
      if (!pivot.empty()) c.pivot = parseVec3(pivot, "--pivot");
      if (!trans.empty()) c.trans = parseVec3(trans, "--trans");
      return c;
    }
    if (cmd == "scale") {
      mhg::ScaleCommand c;
      c.node = node;
      if (!scaleRot.empty()) c.rot = parseNumber(scaleRot, "--rot");
      if (!scaleTrans.empty()) c.trans = parseNumber(scaleTrans, "--trans");
      return c;
    }
    if (cmd == "timewarp") {
      mhg::TimeWarpCommand c;
      c.node = node;
      if (!speed.empty()) c.speed = parseNumber(speed, "--speed");
      if (!delay.empty()) c.delay = parseNumber(delay, "--delay");
      if (!hold.empty()) c.hold = parseNumber(hold, "--hold");
      c.releaseHold = release;
      return c;
    }
    if (cmd == "reset") return mhg::ResetCommand{resetNode};
    if (cmd == "play") return mhg::PlaybackCommand{K::Play, 0.0};
    if (cmd == "pause") return mhg::PlaybackCommand{K::Pause, 0.0};
    if (cmd == "seek") return mhg::PlaybackCommand{K::Seek, parseNumber(seekTime, "time")};
    if (cmd == "speed") return mhg::PlaybackCommand{K::Speed, parseNumber(playSpeedValue, "speed")};
    return mhg::PlaybackCommand{K::Loop, cmd == "loop" ? 1.0 : 0.0};
  };
  try {
    auto channel = grpc::CreateChannel(server, grpc::InsecureChannelCredentials());
    if (!channel->WaitForConnected(std::chrono::system_clock::now() +
                                   std::chrono::microseconds(static_cast<int64_t>(ctx.timeout * 1e6))))
      throw Failure("UNAVAILABLE: cannot reach mhg-server at " + server);
    ctx.stub = mhg::v1::MotionService::NewStub(channel);
    namespace v1 = mhg::v1;
    if (cmd == "info") mhg::ctl::printInfo(ctx);
    else if (cmd == "nodes") mhg::ctl::printNodes(ctx, dot);
    else if (cmd == "state") mhg::ctl::printState(ctx);
    else if (cmd == "frame") {
      if (frameTime.empty()) mhg::ctl::printFrame(ctx, nullptr, frameNode);
      else {
        const double t = parseNumber(frameTime, "time");
        mhg::ctl::printFrame(ctx, &t, frameNode);
      }
    } else if (cmd == "watch") mhg::ctl::watch(ctx, watchSeconds, watchRate);
    else {
      mhg::ctl::send(ctx, mutation());
    }
  } catch (const Failure& e) {
    std::fprintf(stderr, "mhg-ctl %s: %s\n", cmd.c_str(), e.what());
    return 1;
  }
  return 0;
}
