// mhg-ctl: drive an mhg-server from the command line (design section 5).
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>

#include "mhg/control/command_text.h"
#include "mhg/net/rpc.h"
#include "mhg/net/security_flags.h"
#include "reports.h"

namespace {

using mhg::ctl::Failure;

// What the user wrote for one verb's words, kept until the command line is parsed.
struct VerbOptions {
  const mhg::Verb* verb = nullptr;
  CLI::App* sub = nullptr;
  std::vector<mhg::VerbWord> words;
  std::deque<std::string> values;  // one per word that takes a value
  std::deque<bool> flags;          // one per flag
};

// The command table's verbs as subcommands; their words are parsed by the command grammar,
// so mhg-ctl, scripts and the server say the same thing about a bad value.
void addVerb(CLI::App& app, const mhg::Verb& verb, bool& json, std::deque<VerbOptions>& out) {
  VerbOptions& o = out.emplace_back();
  o.verb = &verb;
  o.sub = app.add_subcommand(verb.name, verb.help);
  o.sub->add_flag("--json", json, "machine-readable output");
  o.words = mhg::verbWords(verb);
  for (const mhg::VerbWord& w : o.words) {
    std::string help = w.help;
    if (!w.choices.empty()) {
      help += " (";
      for (size_t i = 0; i < w.choices.size(); ++i) help += (i ? ", " : "") + w.choices[i];
      help += ")";
    }
    if (w.metavar.empty()) {
      o.sub->add_flag(w.name, o.flags.emplace_back(false), help);
      continue;
    }
    CLI::Option* opt = o.sub->add_option(w.name, o.values.emplace_back(), help)->type_name(w.metavar);
    if (w.positional && w.required) opt->required();
  }
}

// The words the user gave, in the grammar's order.
std::vector<std::string> commandLine(const VerbOptions& o) {
  std::vector<std::string> words{o.verb->name};
  size_t value = 0, flag = 0;
  for (const mhg::VerbWord& w : o.words) {
    if (w.metavar.empty()) {
      if (o.flags[flag++]) words.push_back(w.name);
      continue;
    }
    const CLI::Option* opt = o.sub->get_option(w.name);
    const std::string& v = o.values[value++];
    if (opt->count() == 0) continue;
    if (!w.positional) words.push_back(w.name);
    words.push_back(v);
  }
  return words;
}

double parseTime(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0') throw Failure("bad time '" + s + "': expected a number");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mhg-ctl: inspect and edit the motion of a scene served by mhg-server."};
  app.require_subcommand(1);
  app.fallthrough();  // the connection flags may follow the verb too
  std::string server = "127.0.0.1:50051", client = "mhg-ctl";
  mhg::ctl::Context ctx;
  app.add_option("--server", server, "server address HOST:PORT")->capture_default_str();
  app.add_option("--timeout", ctx.timeout, "seconds to wait for the server")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--client", client, "client name under which selections are made")->capture_default_str();
  app.add_flag("--json", ctx.json, "machine-readable output");
  mhg::net::SecurityFlags security;
  mhg::net::addSecurityFlags(app, &security);

  auto json = [&](CLI::App* sub) {
    sub->add_flag("--json", ctx.json, "machine-readable output");
    return sub;
  };

  json(app.add_subcommand("info", "scene summary"));
  json(app.add_subcommand("health", "whether the server is serving (exit 0), for readiness probes"));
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
  watch->add_option("--seconds", watchSeconds, "how long to watch")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  watch->add_option("--rate", watchRate, "frames per second to ask for")->capture_default_str();

  std::deque<VerbOptions> verbs;
  for (const mhg::Verb& verb : mhg::verbs()) addVerb(app, verb, ctx.json, verbs);

  CLI11_PARSE(app, argc, argv);
  const std::string cmd = app.get_subcommands().front()->get_name();
  const VerbOptions* verb = nullptr;
  for (const VerbOptions& v : verbs)
    if (v.sub->parsed()) verb = &v;
  mhg::Command command;
  try {
    if (verb) command = mhg::parseCommand(commandLine(*verb), client);
  } catch (const std::invalid_argument& e) {
    // The grammar's messages may name the verb already ("freeze: --mode must be ...").
    const std::string what = e.what();
    const bool named = what.rfind(cmd + ": ", 0) == 0;
    std::fprintf(stderr, "mhg-ctl %s\n", (named ? what : cmd + ": " + what).c_str());
    return 1;
  }
  try {
    ctx.security = mhg::net::loadClientSecurity(security);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "mhg-ctl: %s\n", e.what());
    return 1;
  }
  try {
    auto channel = mhg::net::openChannel(server, ctx.security);
    ctx.channel = channel;
    ctx.stub = mhg::v1::MotionService::NewStub(channel);
    std::string why;
    if (!mhg::net::waitConnected(channel, ctx.timeout, ctx.security, &why))
      throw Failure("UNAVAILABLE: cannot reach mhg-server at " + server + " (" + why + ")");
    namespace v1 = mhg::v1;
    if (cmd == "info")
      mhg::ctl::printInfo(ctx);
    else if (cmd == "health")
      mhg::ctl::checkHealth(ctx);
    else if (cmd == "nodes")
      mhg::ctl::printNodes(ctx, dot);
    else if (cmd == "state")
      mhg::ctl::printState(ctx);
    else if (cmd == "frame") {
      if (frameTime.empty())
        mhg::ctl::printFrame(ctx, nullptr, frameNode);
      else {
        const double t = parseTime(frameTime);
        mhg::ctl::printFrame(ctx, &t, frameNode);
      }
    } else if (cmd == "watch")
      mhg::ctl::watch(ctx, watchSeconds, watchRate);
    else
      mhg::ctl::send(ctx, command);
  } catch (const Failure& e) {
    std::fprintf(stderr, "mhg-ctl %s: %s\n", cmd.c_str(), e.what());
    return 1;
  }
  return 0;
}
