#include "mhg/hierarchy/command_text.h"

#include <cmath>
#include <map>
#include <set>
#include <sstream>

namespace mhg {
namespace {

double number(const std::string& text, const std::string& what) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument(what + ": '" + text + "' is not a number");
  return v;
}

int integer(const std::string& text, const std::string& what) {
  const double v = number(text, what);
  if (v != std::floor(v) || std::abs(v) > 1e9) throw std::invalid_argument(what + ": '" + text + "' is not an integer");
  return static_cast<int>(v);
}

Vec3 vec3(const std::string& text, const std::string& what) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string p; std::getline(ss, p, ',');) parts.push_back(p);
  if (parts.size() != 3) throw std::invalid_argument(what + ": '" + text + "' is not x,y,z");
  return {number(parts[0], what), number(parts[1], what), number(parts[2], what)};
}

// Positional words and --flag values (flags in `valued`; `bare` flags take no value).
struct Parsed {
  std::vector<std::string> positional;
  std::map<std::string, std::string> flags;
};

Parsed split(const std::vector<std::string>& words, const std::set<std::string>& valued,
             const std::set<std::string>& bare = {}) {
  Parsed p;
  for (size_t i = 1; i < words.size(); ++i) {
    const std::string& w = words[i];
    if (w.rfind("--", 0) == 0) {
      if (bare.count(w)) {
        p.flags[w] = "";
      } else if (valued.count(w)) {
        if (i + 1 >= words.size()) throw std::invalid_argument(words[0] + ": " + w + " needs a value");
        p.flags[w] = words[++i];
      } else {
        throw std::invalid_argument(words[0] + ": unknown option " + w);
      }
    } else {
      p.positional.push_back(w);
    }
  }
  return p;
}

void expectPositional(const Parsed& p, const std::string& verb, size_t min, size_t max, const char* usage) {
  if (p.positional.size() < min || p.positional.size() > max)
    throw std::invalid_argument(verb + ": expected " + usage);
}

}  // namespace

std::vector<std::string> splitWords(const std::string& line) {
  std::vector<std::string> words;
  std::stringstream ss(line);
  for (std::string w; ss >> w;) words.push_back(w);
  return words;
}

Command parseCommand(const std::vector<std::string>& words, const std::string& client) {
  if (words.empty()) throw std::invalid_argument("empty command");
  const std::string& verb = words[0];
  if (verb == "select") {
    const Parsed p = split(words, {"--layer", "--node"});
    expectPositional(p, verb, 0, 0, "--layer L [--node N]");
    if (!p.flags.count("--layer")) throw std::invalid_argument("select: --layer is required");
    return SelectCommand{client, integer(p.flags.at("--layer"), "--layer"),
                         p.flags.count("--node") ? integer(p.flags.at("--node"), "--node") : -1};
  }
  if (verb == "freeze" || verb == "unfreeze") {
    const Parsed p = split(words, verb == "freeze" ? std::set<std::string>{"--mode"} : std::set<std::string>{});
    expectPositional(p, verb, 1, 1, "a node id");
    FreezeMode mode = FreezeMode::None;
    if (verb == "freeze") {
      const std::string m = p.flags.count("--mode") ? p.flags.at("--mode") : "rest";
      if (m != "rest" && m != "hold") throw std::invalid_argument("freeze: --mode must be rest or hold, not '" + m + "'");
      mode = m == "hold" ? FreezeMode::Hold : FreezeMode::Rest;
    }
    return FreezeCommand{integer(p.positional[0], "node"), mode};
  }
  if (verb == "offset") {
    const Parsed p = split(words, {"--rot", "--pivot", "--trans"});
    expectPositional(p, verb, 1, 1, "a node id");
    OffsetCommand c;
    c.node = integer(p.positional[0], "node");
    if (p.flags.count("--rot")) c.rot = vec3(p.flags.at("--rot"), "--rot");
    if (p.flags.count("--pivot")) c.pivot = vec3(p.flags.at("--pivot"), "--pivot");
    if (p.flags.count("--trans")) c.trans = vec3(p.flags.at("--trans"), "--trans");
    return c;
  }
  if (verb == "scale") {
    const Parsed p = split(words, {"--rot", "--trans"});
    expectPositional(p, verb, 1, 1, "a node id");
    ScaleCommand c;
    c.node = integer(p.positional[0], "node");
    if (p.flags.count("--rot")) c.rot = number(p.flags.at("--rot"), "--rot");
    if (p.flags.count("--trans")) c.trans = number(p.flags.at("--trans"), "--trans");
    return c;
  }
  if (verb == "timewarp") {
    const Parsed p = split(words, {"--speed", "--delay", "--hold"}, {"--release"});
    expectPositional(p, verb, 1, 1, "a node id");
    TimeWarpCommand c;
    c.node = integer(p.positional[0], "node");
    if (p.flags.count("--speed")) c.speed = number(p.flags.at("--speed"), "--speed");
    if (p.flags.count("--delay")) c.delay = number(p.flags.at("--delay"), "--delay");
    if (p.flags.count("--hold")) c.hold = number(p.flags.at("--hold"), "--hold");
    c.releaseHold = p.flags.count("--release") > 0;
    return c;
  }
  if (verb == "reset") {
    const Parsed p = split(words, {});
    expectPositional(p, verb, 0, 1, "at most one node id");
    return ResetCommand{p.positional.empty() ? -1 : integer(p.positional[0], "node")};
  }
  using K = PlaybackCommand::Kind;
  if (verb == "play" || verb == "pause" || verb == "loop" || verb == "once") {
    expectPositional(split(words, {}), verb, 0, 0, "no arguments");
    if (verb == "play") return PlaybackCommand{K::Play, 0.0};
    if (verb == "pause") return PlaybackCommand{K::Pause, 0.0};
    return PlaybackCommand{K::Loop, verb == "loop" ? 1.0 : 0.0};
  }
  if (verb == "seek" || verb == "speed") {
    const Parsed p = split(words, {});
    expectPositional(p, verb, 1, 1, verb == "seek" ? "a scene time" : "a speed");
    return PlaybackCommand{verb == "seek" ? K::Seek : K::Speed, number(p.positional[0], verb)};
  }
  throw std::invalid_argument("unknown command '" + verb + "'");
}

}  // namespace mhg
