#include "mhg/xr_runtime/script.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mhg/xr_runtime/interaction_profiles.h"

namespace mhg::xr {

Pose compose(const Pose& a, const Pose& b) {
  return {(a.orientation * b.orientation).normalized(), a.orientation * b.position + a.position};
}

Pose inverse(const Pose& p) {
  const Quatf q = p.orientation.conjugate();
  return {q, -(q * p.position)};
}

Pose PoseTrack::at(double t) const {
  if (t <= keys.front().t) return keys.front().pose;
  if (t >= keys.back().t) return keys.back().pose;
  const auto next = std::upper_bound(keys.begin(), keys.end(), t, [](double v, const PoseKey& k) { return v < k.t; });
  const PoseKey& b = *next;
  const PoseKey& a = *(next - 1);
  const float s = static_cast<float>((t - a.t) / (b.t - a.t));
  return {a.pose.orientation.slerp(s, b.pose.orientation).normalized(),
          a.pose.position + s * (b.pose.position - a.pose.position)};
}

Script::Sample Script::input(const std::string& path, double t) const {
  Sample s;
  for (const InputKey& k : inputs) {
    if (k.t > t) break;
    if (k.path != path) continue;
    if (k.x != s.x || k.y != s.y || s.changedAt < 0) s.changedAt = k.t;
    s.x = k.x;
    s.y = k.y;
  }
  return s;
}

Script defaultScript() {
  Script s;
  auto still = [](Vec3f p) { return PoseTrack{{PoseKey{0.0, Pose{Quatf::Identity(), p}}}}; };
  s.head = still({0.0f, 1.6f, 0.0f});
  s.grip[0] = s.aim[0] = still({-0.2f, 1.4f, -0.4f});
  s.grip[1] = s.aim[1] = still({0.2f, 1.4f, -0.4f});
  return s;
}

namespace {

using nlohmann::json;

struct Reader {
  std::string source;
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw ScriptError(source + ": " + where + ": " + what);
  }
  double number(const json& j, const std::string& where) const {
    if (!j.is_number() || !std::isfinite(j.get<double>())) fail(where, "expected a number");
    return j.get<double>();
  }
  double time(const json& key, const std::string& where) const {
    if (!key.contains("t")) fail(where, "missing \"t\" (seconds since the instance was created)");
    const double t = number(key["t"], where + ".t");
    if (t < 0) fail(where + ".t", "a time before the instance was created");
    return t;
  }
  Vec3f vec3(const json& j, const std::string& where) const {
    if (!j.is_array() || j.size() != 3) fail(where, "expected [x, y, z]");
    return {float(number(j[0], where)), float(number(j[1], where)), float(number(j[2], where))};
  }
  Quatf quat(const json& j, const std::string& where) const {
    if (!j.is_array() || j.size() != 4) fail(where, "expected a quaternion [x, y, z, w]");
    Quatf q(float(number(j[3], where)), float(number(j[0], where)), float(number(j[1], where)), float(number(j[2], where)));
    if (!(q.norm() > 1e-6f)) fail(where, "a quaternion of length 0");
    return q.normalized();
  }
  void onlyKeys(const json& j, std::initializer_list<const char*> keys, const std::string& where) const {
    if (!j.is_object()) fail(where, "expected an object");
    for (const auto& [k, v] : j.items())
      if (std::none_of(keys.begin(), keys.end(), [&](const char* a) { return k == a; })) fail(where, "unknown key \"" + k + "\"");
  }
  // A track: one key object or a list of them, times rising.
  PoseTrack track(const json& j, const std::string& where, const PoseTrack& fallback) const {
    const json list = j.is_array() ? j : json::array({j});
    if (list.empty()) fail(where, "an empty list of poses");
    PoseTrack out;
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string at = where + "[" + std::to_string(i) + "]";
      onlyKeys(list[i], {"t", "position", "orientation"}, at);
      PoseKey k;
      k.t = list[i].contains("t") ? time(list[i], at) : 0.0;
      // What a key leaves out it keeps from the key before (the first, from the default).
      const Pose base = out.keys.empty() ? fallback.at(k.t) : out.keys.back().pose;
      k.pose.position = list[i].contains("position") ? vec3(list[i]["position"], at + ".position") : base.position;
      k.pose.orientation = list[i].contains("orientation") ? quat(list[i]["orientation"], at + ".orientation") : base.orientation;
      if (!out.keys.empty() && k.t <= out.keys.back().t) fail(at + ".t", "times must rise");
      out.keys.push_back(k);
    }
    return out;
  }
};

}  // namespace

Script parseScript(const std::string& text, const std::string& source) {
  Reader r{source};
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw ScriptError(source + ": not JSON: " + e.what());
  }
  r.onlyKeys(root, {"interaction_profile", "head", "left", "right", "inputs", "events"}, "script");
  Script s = defaultScript();
  if (root.contains("interaction_profile")) {
    if (!root["interaction_profile"].is_string()) r.fail("interaction_profile", "expected a path string");
    s.interactionProfile = root["interaction_profile"].get<std::string>();
  }
  const InteractionProfile* profile = findProfile(s.interactionProfile);
  if (!profile) r.fail("interaction_profile", "unknown profile \"" + s.interactionProfile + "\"");
  if (root.contains("head")) s.head = r.track(root["head"], "head", s.head);
  for (int h = 0; h < 2; ++h) {
    const char* name = h == 0 ? "left" : "right";
    if (!root.contains(name)) continue;
    r.onlyKeys(root[name], {"grip", "aim"}, name);
    if (root[name].contains("grip")) s.grip[h] = s.aim[h] = r.track(root[name]["grip"], std::string(name) + ".grip", s.grip[h]);
    if (root[name].contains("aim")) s.aim[h] = r.track(root[name]["aim"], std::string(name) + ".aim", s.grip[h]);
  }
  if (root.contains("inputs")) {
    if (!root["inputs"].is_array()) r.fail("inputs", "expected a list");
    for (size_t i = 0; i < root["inputs"].size(); ++i) {
      const json& j = root["inputs"][i];
      const std::string at = "inputs[" + std::to_string(i) + "]";
      r.onlyKeys(j, {"t", "path", "value"}, at);
      InputKey k;
      k.t = r.time(j, at);
      if (!j.contains("path") || !j["path"].is_string()) r.fail(at + ".path", "expected an input path");
      k.path = j["path"].get<std::string>();
      const auto bound = resolveBinding(*profile, k.path);
      if (!bound || bound->sourcePath != k.path || bound->kind == SourceKind::Pose || bound->kind == SourceKind::Haptic)
        r.fail(at + ".path", "\"" + k.path + "\" is not an input of " + s.interactionProfile +
                                 " (poses are scripted under \"left\"/\"right\"; a stick takes [x, y] on its own path)");
      if (!j.contains("value")) r.fail(at, "missing \"value\"");
      const json& v = j["value"];
      if (bound->kind == SourceKind::Vector2) {
        if (!v.is_array() || v.size() != 2) r.fail(at + ".value", "expected [x, y] for a stick or pad");
        k.x = float(r.number(v[0], at + ".value"));
        k.y = float(r.number(v[1], at + ".value"));
        if (std::abs(k.x) > 1 || std::abs(k.y) > 1) r.fail(at + ".value", "a stick's axes lie in [-1, 1]");
      } else {
        k.x = v.is_boolean() ? (v.get<bool>() ? 1.0f : 0.0f) : float(r.number(v, at + ".value"));
        if (k.x < 0 || k.x > 1) r.fail(at + ".value", "a button or trigger lies in [0, 1]");
      }
      s.inputs.push_back(k);
    }
    std::stable_sort(s.inputs.begin(), s.inputs.end(), [](const InputKey& a, const InputKey& b) { return a.t < b.t; });
  }
  if (root.contains("events")) {
    if (!root["events"].is_array()) r.fail("events", "expected a list");
    for (size_t i = 0; i < root["events"].size(); ++i) {
      const json& j = root["events"][i];
      const std::string at = "events[" + std::to_string(i) + "]";
      r.onlyKeys(j, {"t", "type"}, at);
      EventKey k;
      k.t = r.time(j, at);
      const std::string type = j.value("type", "");
      if (type == "exit_request") k.kind = ScriptEvent::ExitRequest;
      else if (type == "loss_pending") k.kind = ScriptEvent::LossPending;
      else r.fail(at + ".type", "expected \"exit_request\" or \"loss_pending\"");
      s.events.push_back(k);
    }
    std::stable_sort(s.events.begin(), s.events.end(), [](const EventKey& a, const EventKey& b) { return a.t < b.t; });
  }
  return s;
}

Script loadScript(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScriptError(path + ": cannot open the script");
  std::ostringstream text;
  text << in.rdbuf();
  return parseScript(text.str(), path);
}

}  // namespace mhg::xr
