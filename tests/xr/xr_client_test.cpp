// mhg-xr on the headless OpenXR runtime against a real mhg-server on loopback: frames pulled
// at the predicted display times, eyes as the desktop renderer draws them, a scripted hand
// that selects and drags a node, edits by another client in the headset's images, and the
// messages and exit codes of what can go wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "../support/certificates.h"
#include "../support/server_process.h"
#include "../support/temp_dir.h"
#include "controllers.h"
#include "mhg/auth/auth_file.h"
#include "mhg/hierarchy/clock.h"
#include "mhg/imaging/png.h"
#include "mhg/net/session.h"
#include "mhg/render/splat_renderer.h"
#include "mhg/viewer/viewer.h"
#include "stage_view.h"

namespace mhg::test {
namespace {

using nlohmann::json;
constexpr int kEyeW = 160, kEyeH = 144;
const char* kClient = "xr-test";

std::vector<std::string> sceneArgs() {
  return {"--scene", "robot_arm",   "--gaussians", "3000",    "--sh-degree",
          "1",       "--fit-steps", "300",         "--cache", MHG_TEST_CACHE_DIR};
}

struct XrRun {
  std::vector<std::string> args;
  std::vector<std::string> env;
};

// mhg-xr on the headless runtime with small eyes; `env` adds to the runtime's settings.
std::unique_ptr<ChildProcess> startXr(const std::vector<std::string>& args, std::vector<std::string> env = {}) {
  std::vector<std::string> argv = {MHG_XR_BIN, "--client", kClient};
  argv.insert(argv.end(), args.begin(), args.end());
  env.push_back(std::string("XR_RUNTIME_JSON=") + MHG_XR_RUNTIME_JSON);
  env.push_back("MHG_XR_VIEW_SIZE=" + std::to_string(kEyeW) + "x" + std::to_string(kEyeH));
  ChildOptions o;
  o.env = env;
  return std::make_unique<ChildProcess>(argv, o);
}

std::vector<json> readFrameLog(const std::string& path) {
  std::vector<json> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(json::parse(line));
  return lines;
}

std::vector<json> renderedFrames(const std::string& path) {
  std::vector<json> out;
  for (json& j : readFrameLog(path))
    if (j["rendered"].get<bool>()) out.push_back(std::move(j));
  return out;
}

Camera cameraOf(const json& c) {
  Camera cam;
  cam.width = c[0];
  cam.height = c[1];
  cam.fx = c[2];
  cam.fy = c[3];
  cam.cx = c[4];
  cam.cy = c[5];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) cam.R(i, j) = c[6 + 3 * i + j];
  for (int i = 0; i < 3; ++i) cam.t(i) = c[15 + i];
  return cam;
}

// The test's own client: a view of the same server, for references and edits.
struct Observer {
  explicit Observer(const std::string& address, bool includeLocal = false) : session(options(address, includeLocal)) {
    if (!session.waitLive(60)) throw std::runtime_error("observer: " + session.status().message);
    for (int i = 0; i < 200 && !session.state(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  static net::SessionOptions options(const std::string& address, bool includeLocal) {
    net::SessionOptions o;
    o.address = address;
    o.client = "observer";
    o.rateHz = 0;
    o.includeLocal = includeLocal;
    return o;
  }
  uint64_t send(const Command& c) {
    const CommandResult r = session.send(c);
    if (!r.ok) throw std::runtime_error(r.error);
    for (int i = 0; i < 200 && (!session.state() || session.state()->version < r.version); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return r.version;
  }
  MotionFrame frameAt(double t) {
    MotionFrame f;
    if (!session.pull(t, 2.0, &f)) throw std::runtime_error("observer: no frame");
    return f;
  }
  net::ClientSession session;
};

bool waitFor(const std::function<bool()>& done, double seconds) {
  const double end = steadySeconds() + seconds;
  while (steadySeconds() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

TEST(MhgXr, WithoutARuntimeItSaysWhichToUseAndExits2) {
  TempDir dir;
  // No runtime at all, then a manifest that is not one.
  std::ofstream(dir.file("bad.json")) << "{ not json";
  for (const std::string& json : {dir.file("missing.json"), dir.file("bad.json")}) {
    ChildOptions o;
    o.env = {"XR_RUNTIME_JSON=" + json};
    ChildProcess xr({MHG_XR_BIN, "--server", "127.0.0.1:1"}, o);
    const ProcessResult r = xr.wait(60);
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("XR_ERROR_RUNTIME_UNAVAILABLE"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(std::string("XR_RUNTIME_JSON=") + MHG_XR_RUNTIME_JSON), std::string::npos) << r.err;
  }
  // A runtime that refuses its script: its message, and exit 2.
  std::ofstream(dir.file("script.json")) << R"({"head": {"position": [0, "up", 0]}})";
  auto xr = startXr({"--server", "127.0.0.1:1"}, {"MHG_XR_SCRIPT=" + dir.file("script.json")});
  ProcessResult r = xr->wait(60);
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_NE(r.err.find("script.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("XR_ERROR_INITIALIZATION_FAILED"), std::string::npos) << r.err;
  // Bad flags.
  r = run({MHG_XR_BIN, "--pull-timeout", "-1"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--pull-timeout"), std::string::npos) << r.err;
  r = run({MHG_XR_BIN, "--background", "red"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--background"), std::string::npos) << r.err;
  r = run({MHG_XR_BIN, "--help"});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_NE(r.out.find("--frame-log"), std::string::npos);
}

TEST(MhgXr, PullsTheFrameAtEachPredictedDisplayTime) {
  TempDir dir;
  ServerProcess server(sceneArgs());
  Observer obs(server.address());
  const double duration = obs.session.scene()->duration;
  // The playback clock's anchor, known to within one loopback round trip.
  obs.send(PlaybackCommand{PlaybackCommand::Kind::Pause, 0});
  obs.send(PlaybackCommand{PlaybackCommand::Kind::Seek, 0.0});
  const double before = steadySeconds();
  const CommandResult play = obs.session.send(PlaybackCommand{PlaybackCommand::Kind::Play, 0});
  const double after = steadySeconds();
  ASSERT_TRUE(play.ok);
  const double anchor = 0.5 * (before + after);
  auto xr = startXr({"--server", server.address(), "--frames", "60", "--frame-log", dir.file("frames.jsonl")});
  const ProcessResult r = xr->wait(120);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::vector<json> frames = renderedFrames(dir.file("frames.jsonl"));
  ASSERT_EQ(frames.size(), 60u);
  int pulled = 0;
  double worst = 0.0;
  for (const json& f : frames) {
    if (!f["pulled"].get<bool>() || f["version"].get<uint64_t>() < play.version) continue;
    pulled++;
    const double expected = wrapTime((f["display_steady"].get<double>() - anchor) / duration, true);
    double err = std::abs(f["scene_time"].get<double>() - expected);
    err = std::min(err, 1.0 - err);  // across the loop's wrap
    worst = std::max(worst, err * duration);
    EXPECT_DOUBLE_EQ(f["frame_time"].get<double>(), f["scene_time"].get<double>())
        << "the frame drawn is the one asked for";
  }
  std::printf("pulled %d of 60 frames in time; worst scene-time error %.3f ms (anchor known to %.3f ms)\n", pulled,
              worst * 1e3, (after - before) * 1e3);
  EXPECT_GE(pulled, 50) << "the pulls are answered within 3 ms on loopback";
  EXPECT_LE(worst, 1e-3 + 0.5 * (after - before)) << "scene seconds";
  for (size_t i = 1; i < frames.size(); ++i)
    EXPECT_GT(frames[i]["display_time"].get<int64_t>(), frames[i - 1]["display_time"].get<int64_t>());
}

TEST(MhgXr, ConnectsWithTlsAndAToken) {
  TempDir dir;
  const Certificates certs = makeCertificates(dir);
  const std::string token = "headset-token-42";
  std::ofstream(dir.file("auth")) << mhg::auth::authLine("headset", mhg::auth::Role::Editor, token) << "\n";
  std::vector<std::string> args = sceneArgs();
  args.insert(args.end(), {"--tls-cert", certs.serverCert, "--tls-key", certs.serverKey, "--auth", dir.file("auth")});
  ServerProcess server(args);
  auto xr = startXr(
      {"--server", server.address(), "--frames", "20", "--tls-ca", certs.ca, "--frame-log", dir.file("frames.jsonl")},
      {"MHG_TOKEN=" + token});
  ProcessResult r = xr->wait(120);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  int pulled = 0;
  for (const json& f : renderedFrames(dir.file("frames.jsonl"))) pulled += f["pulled"].get<bool>();
  EXPECT_GE(pulled, 10) << "frames pulled over TLS with the token";
  // A token the server does not know: the headset shows the refusal and keeps trying.
  xr = startXr({"--server", server.address(), "--tls-ca", certs.ca}, {"MHG_TOKEN=wrong"});
  std::this_thread::sleep_for(std::chrono::seconds(3));
  r = xr->stop(SIGTERM, 30);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("unknown token"), std::string::npos) << r.err;
}

TEST(MhgXr, EyesMatchTheDesktopRendererWithTheStereoShiftOfTheirDepth) {
  TempDir dir;
  ServerProcess server(sceneArgs());
  Observer obs(server.address());
  obs.send(PlaybackCommand{PlaybackCommand::Kind::Pause, 0});
  obs.send(PlaybackCommand{PlaybackCommand::Kind::Seek, 0.3});
  std::filesystem::create_directories(dir.file("eyes"));
  auto xr =
      startXr({"--server", server.address(), "--frames", "4", "--no-overlay", "--frame-log", dir.file("frames.jsonl")},
              {"MHG_XR_CAPTURE_DIR=" + dir.file("eyes")});
  const ProcessResult r = xr->wait(120);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::vector<json> frames = renderedFrames(dir.file("frames.jsonl"));
  ASSERT_EQ(frames.size(), 4u);
  const json& last = frames.back();
  EXPECT_DOUBLE_EQ(last["frame_time"].get<double>(), 0.3);

  // The desktop path: the same scene, frame and cameras, drawn by SplatRenderer::render.
  render::VulkanContext context;
  render::SplatRenderer renderer(context);
  const auto scene = obs.session.scene();
  renderer.setScene(scene->cloud, scene->nodeColors());
  std::vector<Rigid> globals;
  for (const NodeFrame& n : obs.frameAt(0.3).nodes) globals.push_back(n.global);
  renderer.setNodeTransforms(globals);
  Camera cams[2];
  Image eyes[2];
  for (int e = 0; e < 2; ++e) {
    cams[e] = cameraOf(last["cameras"][e]);
    eyes[e] = readPng(dir.file("eyes/frame000003_view" + std::to_string(e) + ".png"));
    const Image reference = renderer.render(cams[e], {Vec3f(0.05f, 0.05f, 0.06f)});
    const double db = psnr(eyes[e], reference);
    std::printf("eye %d: %.1f dB against the desktop renderer\n", e, db);
    EXPECT_GE(db, 40.0) << "eye " << e;
  }
  // Written through a UNORM view of the sRGB images (the runtime makes them mutable), or, where
  // a runtime refuses that, through the sRGB format: the same bytes either way.
  EXPECT_NE(r.err.find("written as " + std::to_string(VK_FORMAT_R8G8B8A8_UNORM)), std::string::npos) << r.err;
  {
    TempDir srgb;
    std::filesystem::create_directories(srgb.file("eyes"));
    auto plain = startXr({"--server", server.address(), "--frames", "4", "--no-overlay"},
                         {"MHG_XR_CAPTURE_DIR=" + srgb.file("eyes"), "MHG_XR_MUTABLE_FORMAT=0"});
    const ProcessResult p = plain->wait(120);
    ASSERT_EQ(p.exitCode, 0) << p.err;
    EXPECT_NE(p.err.find("refuses a mutable-format swapchain"), std::string::npos) << p.err;
    EXPECT_NE(p.err.find("written as " + std::to_string(VK_FORMAT_R8G8B8A8_SRGB)), std::string::npos) << p.err;
    for (int e = 0; e < 2; ++e) {
      const double db = psnr(readPng(srgb.file("eyes/frame000003_view" + std::to_string(e) + ".png")), eyes[e]);
      std::printf("eye %d through sRGB against through UNORM: %.1f dB\n", e, db);
      EXPECT_GE(db, 50.0) << "eye " << e;
    }
  }
  // The foreground's horizontal shift between the eyes: IPD f / depth (plus the eyes'
  // principal points' offset), from the coverage-weighted centre of each eye.
  auto centreX = [](const Image& im) {
    double sum = 0, weight = 0;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x) {
        const Vec3f c = im.pixel(x, y);
        const double w = std::max(0.0, static_cast<double>(c.maxCoeff()) - 0.08);
        sum += w * (x + 0.5);
        weight += w;
      }
    return sum / std::max(weight, 1e-9);
  };
  const Vec3 centre = 0.5 * (scene->boundsMin + scene->boundsMax);
  const double depth = 0.5 * (cams[0].toCamera(centre).z() + cams[1].toCamera(centre).z());
  const double ipd = (cams[0].position() - cams[1].position()).norm();  // scene units
  const double expected = ipd * cams[0].fx / depth + (cams[0].cx - cams[1].cx);
  const double shift = centreX(eyes[0]) - centreX(eyes[1]);
  std::printf("stereo shift %.2f px, expected %.2f px (IPD %.4f, depth %.3f scene units)\n", shift, expected, ipd,
              depth);
  EXPECT_NEAR(shift, expected, 0.2 * std::abs(expected));
}

std::string vec(const Vec3& v) {
  char t[128];
  std::snprintf(t, sizeof t, "[%.9f, %.9f, %.9f]", v.x(), v.y(), v.z());
  return t;
}
std::string quat(const Quat& q) {
  char t[160];
  std::snprintf(t, sizeof t, "[%.9f, %.9f, %.9f, %.9f]", q.x(), q.y(), q.z(), q.w());
  return t;
}

TEST(MhgXr, AScriptedHandSelectsANodeAndDragsIt) {
  TempDir dir;
  ServerProcess server(sceneArgs());
  Observer obs(server.address(), true);
  obs.send(PlaybackCommand{PlaybackCommand::Kind::Pause, 0});
  obs.send(PlaybackCommand{PlaybackCommand::Kind::Seek, 0.4});
  const auto scene = obs.session.scene();
  const MotionFrame before = obs.frameAt(0.4);
  // The largest part below the root, where it is at the paused time, in the room.
  int target = -1;
  for (const MotionNode& n : scene->tree.nodes())
    if (n.parent >= 0 && (target < 0 || n.gaussians > scene->tree.node(target).gaussians)) target = n.id;
  ASSERT_GE(target, 0);
  const int layer = scene->tree.node(target).layer;
  const xr::StageView view = xr::StageView::fitting(scene->boundsMin, scene->boundsMax, 0.6);
  const Vec3 onNode = view.toStage(before.nodes[target].global.apply(scene->tree.node(target).canonicalCenter));
  // The hand 25 cm from it, towards the default head, pointing at it (aim = grip).
  const Vec3 head(0, 1.6, 0);
  const Vec3 hand = onNode + 0.25 * (head - onNode).normalized();
  const Quat aim = Quat::FromTwoVectors(Vec3(0, 0, -1), (onNode - hand).normalized());
  // Layer buttons down to the target's layer, the trigger, then squeeze and 10 cm along +x.
  std::string inputs;
  double t = 2.5;
  auto press = [&](const std::string& path, const std::string& on, const std::string& off, double hold) {
    inputs += "{\"t\": " + std::to_string(t) + ", \"path\": \"/user/hand/right/input/" + path + "\", \"value\": " + on +
              "}, {\"t\": " + std::to_string(t + hold) + ", \"path\": \"/user/hand/right/input/" + path +
              "\", \"value\": " + off + "}, ";
  };
  for (int i = 0; i < layer; ++i, t += 0.3) press("a/click", "true", "false", 0.15);
  t += 0.5;
  press("trigger/value", "1.0", "0.0", 0.3);
  t += 1.0;
  const double squeeze = t;
  press("squeeze/value", "1.0", "0.0", 2.0);
  inputs.resize(inputs.size() - 2);  // the last ", "
  std::ofstream(dir.file("script.json"))
      << "{\"interaction_profile\": \"/interaction_profiles/oculus/touch_controller\",\n"
      << " \"right\": {\"grip\": [{\"t\": 0, \"position\": " << vec(hand) << ", \"orientation\": " << quat(aim)
      << "}, {\"t\": " << squeeze + 0.5 << ", \"position\": " << vec(hand) << ", \"orientation\": " << quat(aim)
      << "}, {\"t\": " << squeeze + 1.5 << ", \"position\": " << vec(hand + Vec3(0.1, 0, 0))
      << ", \"orientation\": " << quat(aim) << "}]},\n \"inputs\": [" << inputs
      << "],\n \"events\": [{\"t\": " << squeeze + 3.0 << ", \"type\": \"exit_request\"}]}\n";
  auto xr = startXr({"--server", server.address(), "--frame-log", dir.file("frames.jsonl")},
                    {"MHG_XR_SCRIPT=" + dir.file("script.json"), "MHG_XR_RATE_HZ=45"});

  // The selection shows in the server's state within 0.5 s of the frame that sent it.
  Selection seen;
  double seenAt = 0;
  ASSERT_TRUE(waitFor(
      [&] {
        const auto st = obs.session.state();
        if (st)
          for (const Selection& s : st->selections)
            if (s.client == kClient && s.node >= 0) {
              seen = s;
              seenAt = steadySeconds();
              return true;
            }
        return false;
      },
      60))
      << "no selection";
  const ProcessResult r = xr->wait(60);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  double sentAt = -1;
  for (const json& f : readFrameLog(dir.file("frames.jsonl")))
    for (const auto& e : f["edits"])
      if (sentAt < 0 && e.get<std::string>().find("select") == 0 &&
          e.get<std::string>().find("--node " + std::to_string(target)) != std::string::npos)
        sentAt = f["display_steady"].get<double>();
  ASSERT_GT(sentAt, 0) << "the frame log shows the select";
  EXPECT_LT(seenAt - sentAt, 0.5);
  EXPECT_EQ(seen.layer, layer);
  EXPECT_EQ(seen.node, target) << "the node the ray points at";
  const ProcessResult ctl = run({MHG_CTL_BIN, "--server", server.address(), "state", "--json"});
  ASSERT_EQ(ctl.exitCode, 0) << ctl.err;
  bool listed = false;
  const json ctlState = json::parse(ctl.out);
  for (const json& sel : ctlState["selections"])
    listed |= sel["client"] == kClient && sel["node"] == target && sel["layer"] == layer;
  EXPECT_TRUE(listed) << "mhg-ctl state shows it: " << ctl.out;

  // The drag: the node's anchor moved 0.10 / s along scene +x (stage +x); the others' local
  // motion is as it was.
  ASSERT_TRUE(waitFor([&] { return obs.session.state()->nodes[target].offsetTrans.norm() > 0; }, 5));
  const MotionFrame after = obs.frameAt(0.4);
  const Vec3 moved = after.nodes[target].global.t - before.nodes[target].global.t;
  const Vec3 expected(0.1 / view.scale, 0, 0);
  std::printf("anchor moved %s, expected %s (scene units); offset rot %s\n", vec(moved).c_str(), vec(expected).c_str(),
              vec(obs.session.state()->nodes[target].offsetRot).c_str());
  EXPECT_LT((moved - expected).norm(), 0.05 * expected.norm());
  for (int n = 0; n < scene->tree.size(); ++n) {
    if (n == target) continue;
    EXPECT_TRUE(after.nodes[n].local.R.isApprox(before.nodes[n].local.R, 1e-6)) << n;
    EXPECT_TRUE(after.nodes[n].local.T.isApprox(before.nodes[n].local.T, 1e-6) ||
                (after.nodes[n].local.T - before.nodes[n].local.T).norm() < 1e-6)
        << n;
  }
  EXPECT_NE(r.err.find("oculus/touch_controller"), std::string::npos) << "the log names the controllers";
  EXPECT_NE(r.err.find("session state EXITING"), std::string::npos);
}

TEST(MhgXr, AFreezeFromAnotherClientShowsInTheHeadset) {
  TempDir dir;
  ServerProcess server(sceneArgs());
  Observer obs(server.address());
  const auto scene = obs.session.scene();
  std::filesystem::create_directories(dir.file("eyes"));
  // Coloured by node, so each pixel says whose it is.
  auto xr = startXr(
      {"--server", server.address(), "--no-overlay", "--colour-by-node", "--frame-log", dir.file("frames.jsonl")},
      {"MHG_XR_CAPTURE_DIR=" + dir.file("eyes"), "MHG_XR_RATE_HZ=20"});
  auto rendered = [&] { return renderedFrames(dir.file("frames.jsonl")).size(); };
  ASSERT_TRUE(waitFor([&] { return rendered() >= 14; }, 60));
  const size_t moving = rendered() - 12;
  // link2 swings; it stops when it and the nodes above it are frozen (mhg-ctl, another client).
  const int node = 2;
  for (int n = 0; n <= node; ++n) {
    const ProcessResult f =
        run({MHG_CTL_BIN, "--server", server.address(), "freeze", std::to_string(n), "--mode", "hold"});
    ASSERT_EQ(f.exitCode, 0) << f.err;
  }
  // The first frame the headset drew with the state that holds all three (a loaded machine may
  // draw several frames before the push arrives).
  ASSERT_TRUE(waitFor([&] { return obs.session.state()->nodes[node].freeze == FreezeMode::Hold; }, 10));
  const uint64_t frozenVersion = obs.session.state()->version;
  auto firstFrozen = [&]() -> std::optional<size_t> {
    const std::vector<json> frames = renderedFrames(dir.file("frames.jsonl"));
    for (size_t k = 0; k < frames.size(); ++k)
      if (frames[k]["version"].get<uint64_t>() >= frozenVersion) return k;
    return std::nullopt;
  };
  ASSERT_TRUE(waitFor([&] { return firstFrozen().has_value(); }, 60)) << "the headset draws the frozen state";
  const size_t frozenFrom = *firstFrozen();
  ASSERT_TRUE(waitFor([&] { return rendered() >= frozenFrom + 12; }, 60));
  ASSERT_EQ(xr->stop(SIGTERM).exitCode, 0);
  const auto path = [&](size_t k) {
    char name[64];
    std::snprintf(name, sizeof name, "eyes/frame%06zu_view0.png", k);
    return dir.file(name);
  };
  // The share of the node's pixels (or of the other nodes') that changed between two frames;
  // the node's own are those inside its silhouette (edge pixels blend with moving neighbours).
  // A pixel counts as changed when its colour moved by a fifth of the unit cube's diagonal: a
  // part that moves uncovers what was behind it, while the faint tails of a moving neighbour's
  // splats over a still part shift its colours by a few hundredths.
  const Vec3f colour = scene->nodeColors()[node];
  auto changed = [&](const Image& a, const Image& b, bool ofNode) {
    int n = 0, moved = 0;
    auto isNode = [&](int x, int y) {
      return x >= 0 && y >= 0 && x < a.width && y < a.height && (a.pixel(x, y) - colour).norm() < 0.08f;
    };
    for (int y = 0; y < a.height; ++y)
      for (int x = 0; x < a.width; ++x) {
        const bool inside =
            isNode(x, y) && isNode(x - 1, y) && isNode(x + 1, y) && isNode(x, y - 1) && isNode(x, y + 1);
        const bool mine = ofNode ? inside : isNode(x, y);
        if (a.pixel(x, y).maxCoeff() < 0.1f || mine != ofNode) continue;
        n++;
        moved += (a.pixel(x, y) - b.pixel(x, y)).norm() > 0.35f;
      }
    return n ? static_cast<double>(moved) / n : -1.0;
  };
  const Image m0 = readPng(path(moving)), m1 = readPng(path(moving + 10));
  const Image f0 = readPng(path(frozenFrom)), f1 = readPng(path(frozenFrom + 10));
  const double before = changed(m0, m1, true), after = changed(f0, f1, true), others = changed(f0, f1, false);
  std::printf("link2's pixels changed: %.1f%% before the freeze, %.1f%% after; the others' %.1f%%\n", 100 * before,
              100 * after, 100 * others);
  ASSERT_GE(after, 0.0) << "link2 is in view";
  EXPECT_GT(before, 0.05) << "it moved before";
  EXPECT_LT(after, 0.02) << "and stopped";
  EXPECT_GT(others, 0.05) << "while the nodes below it move on";
}

TEST(MhgXr, ShowsALostServerReconnectsAndStopsCleanlyOnSigterm) {
  TempDir dir;
  // A free port with nothing on it yet.
  std::string address;
  {
    ServerProcess first(sceneArgs());
    address = first.address();
    first.stop();
  }
  auto xr = startXr({"--server", address, "--frame-log", dir.file("frames.jsonl")}, {"MHG_XR_RATE_HZ=30"});
  // The session runs without a server (frames with nothing to draw), saying why.
  ASSERT_TRUE(waitFor([&] { return readFrameLog(dir.file("frames.jsonl")).size() >= 10; }, 60));
  EXPECT_TRUE(renderedFrames(dir.file("frames.jsonl")).empty());
  int offline = 0;
  for (const json& f : readFrameLog(dir.file("frames.jsonl"))) offline += f["link"] == "offline";
  EXPECT_GE(offline, 5) << "and the readout says so";
  ServerProcess server(sceneArgs(), 240.0, address);
  // It reconnects on its own and draws pulled frames.
  ASSERT_TRUE(waitFor(
      [&] {
        const auto frames = renderedFrames(dir.file("frames.jsonl"));
        return frames.size() >= 5 && frames.back()["pulled"].get<bool>() && frames.back()["link"] == "live";
      },
      60));
  const ProcessResult r = xr->stop(SIGTERM, 30);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("cannot reach mhg-server at " + address), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stopping: asking the runtime to end the session"), std::string::npos) << r.err;
  const size_t stopping = r.err.find("session state STOPPING"), exiting = r.err.find("session state EXITING");
  ASSERT_NE(stopping, std::string::npos) << r.err;
  ASSERT_NE(exiting, std::string::npos) << r.err;
  EXPECT_LT(stopping, exiting);
}

TEST(MhgXr, ALostSessionIsMadeAgainAndGoesOn) {
  TempDir dir;
  ServerProcess server(sceneArgs());
  std::ofstream(dir.file("lose.json"))
      << R"({"events": [{"t": 1.5, "type": "loss_pending"}, {"t": 3.5, "type": "exit_request"}]})";
  auto xr = startXr({"--server", server.address(), "--frame-log", dir.file("frames.jsonl")},
                    {"MHG_XR_SCRIPT=" + dir.file("lose.json"), "MHG_XR_RATE_HZ=30"});
  const ProcessResult r = xr->wait(60);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  const size_t lost = r.err.find("session state LOSS_PENDING");
  const size_t again = r.err.find("starting a new session");
  ASSERT_NE(lost, std::string::npos) << r.err;
  ASSERT_NE(again, std::string::npos) << r.err;
  EXPECT_LT(lost, again);
  EXPECT_NE(r.err.find("session state READY", again), std::string::npos) << "the new session runs";
  EXPECT_NE(r.err.find("session state EXITING", again), std::string::npos) << "and ends as asked";
  // Frames were drawn, pulled from the server, after the loss as before it.
  const auto frames = renderedFrames(dir.file("frames.jsonl"));
  ASSERT_FALSE(frames.empty());
  const double first = frames.front()["display_steady"].get<double>();
  int before = 0, after = 0;
  for (const json& f : frames)
    (f["display_steady"].get<double>() - first < 1.2 ? before : after) += f["pulled"].get<bool>();
  EXPECT_GT(before, 5);
  EXPECT_GT(after, 5);
}

TEST(MhgXr, EveryControllerProfileGetsItsBindings) {
  // The runtime checks each suggested path against its profile; the profile it picks for the
  // hands is the one the script names, with mhg-xr's bindings.
  TempDir dir;
  ServerProcess server(sceneArgs());
  for (const xr::ProfileBindings& p : xr::suggestedBindings()) {
    std::ofstream(dir.file("profile.json"))
        << "{\"interaction_profile\": \"" << p.profile << "\", \"events\": [{\"t\": 1.0, \"type\": \"exit_request\"}]}";
    auto xr = startXr({"--server", server.address()}, {"MHG_XR_SCRIPT=" + dir.file("profile.json")});
    const ProcessResult r = xr->wait(60);
    EXPECT_EQ(r.exitCode, 0) << p.profile << ": " << r.err;
    EXPECT_NE(r.err.find("right hand: " + p.profile), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("left hand: " + p.profile), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("refused bindings"), std::string::npos) << r.err;
  }
  EXPECT_EQ(xr::suggestedBindings().size(), 5u);
}

}  // namespace
}  // namespace mhg::test
