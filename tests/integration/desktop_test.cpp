// mhg-desktop as users run it, against a real mhg-server on loopback: headless frames with a
// command script (a frozen node's pixels stop changing while its children keep moving), a
// window under Xvfb captured in a screenshot, and the errors users meet.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "../support/certificates.h"
#include "../support/server_process.h"
#include "../support/temp_dir.h"
#include "mhg/auth/auth_file.h"
#include "mhg/net/rpc.h"
#include "mhg/wire/convert.h"
#include "mhg/imaging/png.h"
#include "mhg/splat/rasterizer.h"
#include "view_options.h"

using namespace mhg;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> sceneArgs() {
  return {"--scene", "robot_arm", "--gaussians", "3000", "--sh-degree", "1", "--fit-steps", "300",
          "--cache", MHG_TEST_CACHE_DIR};
}

void writeFile(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// "DIR/frame_0003.png time 0.1234 version 2" lines of a headless run, by frame index.
std::map<int, double> frameTimes(const std::string& out) {
  std::map<int, double> times;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    const size_t at = line.find("frame_");
    const size_t t = line.find(" time ");
    if (at == std::string::npos || t == std::string::npos || line.find(".png") == std::string::npos) continue;
    times[std::stoi(line.substr(at + 6, 4))] = std::stod(line.substr(t + 6));
  }
  return times;
}

// The reference rasterizer's node-of-largest-weight map at scene time t under the server's
// current control state.
std::vector<int32_t> nodeMap(v1::MotionService::Stub& stub, const net::RemoteScene& scene, double t, int w, int h) {
  grpc::ClientContext ctx;
  v1::FrameRequest req;
  req.set_time(t);
  v1::MotionFrame msg;
  EXPECT_TRUE(stub.GetFrame(&ctx, req, &msg).ok());
  MotionFrame frame;
  EXPECT_TRUE(wire::decodeFrame(msg, &frame));
  std::vector<Rigid> transforms;
  for (const NodeFrame& n : frame.nodes) transforms.push_back(n.global);
  desktop::ViewOptions view;  // the client's default camera
  splat::RenderOptions o;
  o.nodeIds = true;
  return splat::render(scene.cloud, view.orbit(scene.boundsMin, scene.boundsMax, w, h).camera(w, h), o, &transforms).nodeId;
}

float pixelDiff(const Image& a, const Image& b, size_t p) {
  float d = 0;
  for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a.color[3 * p + c] - b.color[3 * p + c]));
  return d;
}

}  // namespace

TEST(Desktop, HeadlessFreezeStopsTheNodeWhileOthersMove) {
  test::ServerProcess server(sceneArgs());
  test::TempDir dir;
  const fs::path script = dir.path() / "script.txt";
  // The root (the turning base) frozen where it is: its pixels must stand still while the
  // links above it keep moving on their own local motion.
  writeFile(script, "# test script\n0 speed 2\n4 freeze 0 --mode hold\n");
  const int w = 320, h = 240, frames = 12;
  const test::ProcessResult r =
      test::run({MHG_DESKTOP_BIN, "--server", server.address(), "--headless", "--frames", std::to_string(frames), "--out",
                 (dir.path() / "out").string(), "--width", std::to_string(w), "--height", std::to_string(h), "--script",
                 script.string()},
                120);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("frame 4: freeze 0 --mode hold -> version"), std::string::npos) << r.out;
  const std::map<int, double> times = frameTimes(r.out);
  ASSERT_EQ(times.size(), static_cast<size_t>(frames)) << r.out;

  auto stub = v1::MotionService::NewStub(grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
  net::RemoteScene scene;
  grpc::ClientContext ctx;
  ASSERT_TRUE(net::downloadScene(*stub, &ctx, &scene).ok());
  auto png = [&](int f) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", f);
    return readPng((dir.path() / "out" / name).string());
  };
  // Two frames after the freeze, far enough apart in scene time for the children to move.
  const int a = 5, b = frames - 1;
  ASSERT_GT(std::abs(times.at(b) - times.at(a)), 0.02);
  const Image A = png(a), B = png(b);
  ASSERT_EQ(A.width, w);
  const std::vector<int32_t> idsA = nodeMap(*stub, scene, times.at(a), w, h);
  const std::vector<int32_t> idsB = nodeMap(*stub, scene, times.at(b), w, h);
  int frozen = 0, frozenStill = 0, children = 0, childrenMoved = 0;
  for (size_t p = 0; p < idsA.size(); ++p) {
    const float d = pixelDiff(A, B, p);
    if (idsA[p] == 0 && idsB[p] == 0) {
      ++frozen;
      frozenStill += d < 3.0f / 255.0f;
    } else if (idsA[p] > 0 || idsB[p] > 0) {
      ++children;
      childrenMoved += d > 3.0f / 255.0f;
    }
  }
  std::printf("frozen node: %d of %d pixels unchanged; others: %d of %d changed\n", frozenStill, frozen, childrenMoved,
              children);
  ASSERT_GT(frozen, 100);
  ASSERT_GT(children, 100);
  EXPECT_GE(frozenStill, frozen * 95 / 100) << frozenStill << " of " << frozen << " frozen-node pixels unchanged";
  EXPECT_GE(childrenMoved, children / 4) << childrenMoved << " of " << children << " child pixels changed";
}

TEST(Desktop, HeadlessWithoutAServerSaysSo) {
  std::string address;
  {
    test::ServerProcess first(sceneArgs());
    address = first.address();
  }
  test::TempDir dir;
  const test::ProcessResult r = test::run(
      {MHG_DESKTOP_BIN, "--server", address, "--headless", "--wait", "1", "--out", (dir.path() / "out").string()}, 60);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("cannot reach mhg-server at " + address), std::string::npos) << r.err;
}

TEST(Desktop, HeadlessRidesOutAServerRestart) {
  std::string address;
  test::TempDir dir;
  auto server = std::make_unique<test::ServerProcess>(sceneArgs());
  address = server->address();
  test::ChildProcess desktop({MHG_DESKTOP_BIN, "--server", address, "--headless", "--frames", "40", "--width", "64",
                              "--height", "48", "--rate", "20", "--out", (dir.path() / "out").string()});
  desktop.waitForLine((dir.path() / "out" / "frame_0003.png").string(), 60);
  server->stop();
  server.reset();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  server = std::make_unique<test::ServerProcess>(sceneArgs(), 240.0, address);
  const test::ProcessResult r = desktop.wait(120);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("lost the connection to mhg-server at " + address), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir.path() / "out" / "frame_0039.png"));
}

TEST(Desktop, BadScriptsAndFlagsAreRefusedBeforeConnecting) {
  test::TempDir dir;
  const fs::path script = dir.path() / "bad.txt";
  writeFile(script, "0 play\n3 offset 2 --rot 1,2\n");
  test::ProcessResult r = test::run({MHG_DESKTOP_BIN, "--headless", "--script", script.string()}, 30);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("bad.txt:2: --rot: '1,2' is not x,y,z"), std::string::npos) << r.err;
  writeFile(script, "x freeze 1\n");
  r = test::run({MHG_DESKTOP_BIN, "--headless", "--script", script.string()}, 30);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("bad.txt:1: expected a frame index, got 'x'"), std::string::npos) << r.err;
  writeFile(script, "1 spin 3\n");
  r = test::run({MHG_DESKTOP_BIN, "--headless", "--script", script.string()}, 30);
  EXPECT_NE(r.err.find("unknown command 'spin'"), std::string::npos) << r.err;
  r = test::run({MHG_DESKTOP_BIN, "--headless", "--background", "2,0,0"}, 30);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--background"), std::string::npos) << r.err;
  r = test::run({MHG_DESKTOP_BIN, "--headless", "--width", "0"}, 30);
  EXPECT_NE(r.exitCode, 0);
  r = test::run({MHG_DESKTOP_BIN, "--headless", "--raster", "quads"}, 30);
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find("'quads' is not auto, compute or graphics"), std::string::npos) << r.err;
}

TEST(Desktop, ConnectsWithTlsAndAToken) {
  test::TempDir dir;
  const test::Certificates certs = test::makeCertificates(dir);
  const std::string token = "desk-token-123";
  writeFile(dir.path() / "auth", mhg::auth::authLine("desk", mhg::auth::Role::Viewer, token) + "\n");
  writeFile(dir.path() / "desk.token", token + "\n");
  std::vector<std::string> args = sceneArgs();
  args.insert(args.end(), {"--tls-cert", certs.serverCert, "--tls-key", certs.serverKey, "--auth", (dir.path() / "auth").string()});
  test::ServerProcess server(args);
  test::ProcessResult r = test::run({MHG_DESKTOP_BIN, "--server", server.address(), "--headless", "--frames", "2",
                                     "--width", "64", "--height", "48", "--out", (dir.path() / "out").string(),
                                     "--tls-ca", certs.ca, "--token-file", (dir.path() / "desk.token").string(),
                                     "--raster", "graphics"},
                                    120);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("raster: graphics"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir.path() / "out" / "frame_0001.png"));
  // A CA file that is not there is named before anything connects.
  r = test::run({MHG_DESKTOP_BIN, "--server", server.address(), "--headless", "--tls-ca", dir.file("none.pem")}, 30);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find(dir.file("none.pem") + ": cannot read the CA"), std::string::npos) << r.err;
}

TEST(Desktop, WindowUnderXvfbRendersAndIsCaptured) {
  if (!fs::exists("/usr/bin/xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed (deploy/setup.sh installs it)";
  test::ServerProcess server(sceneArgs());
  test::TempDir dir;
  const fs::path shot = dir.path() / "window.png";
  const test::ProcessResult r =
      test::run({"/usr/bin/env", "MHG_VK_VALIDATION=1", "/usr/bin/xvfb-run", "-a", "-s", "-screen 0 1280x800x24",
                 MHG_DESKTOP_BIN, "--server", server.address(), "--width", "800", "--height", "500", "--quit-after", "40",
                 "--screenshot", shot.string()},
                120);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err.find("vulkan validation"), std::string::npos) << r.err;
  const Image img = readPng(shot.string());
  EXPECT_EQ(img.width, 800);
  EXPECT_EQ(img.height, 500);
  // The right part shows the scene over the background; the left the panel.
  const Vec3f bg = desktop::ViewOptions().background;
  int scenePixels = 0, panelPixels = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Vec3f c = img.pixel(x, y);
      const bool background = (c - bg).cwiseAbs().maxCoeff() < 2.0f / 255.0f;
      if (x > 480 && !background) ++scenePixels;
      if (x < 300 && !background) ++panelPixels;
    }
  EXPECT_GT(scenePixels, 2000);
  EXPECT_GT(panelPixels, 20000);
}

TEST(Desktop, WindowClickSelectsTheNodeUnderTheCursor) {
  if (!fs::exists("/usr/bin/xvfb-run") || !fs::exists("/usr/bin/xdotool"))
    GTEST_SKIP() << "xvfb-run or xdotool is not installed (deploy/setup.sh installs them)";
  test::ServerProcess server(sceneArgs());
  auto stub = v1::MotionService::NewStub(grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
  net::RemoteScene scene;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(net::downloadScene(*stub, &ctx, &scene).ok());
  }
  // Paused at t = 0.3, the reference says which node each pixel shows; click on a pixel deep
  // inside a non-root part, right of the panel.
  const int w = 1200, h = 700;
  const std::vector<int32_t> ids = nodeMap(*stub, scene, 0.3, w, h);
  int clickX = -1, clickY = -1, expected = -1;
  for (int y = 8; y < h - 8 && expected < 0; ++y)
    for (int x = 520; x < w - 8 && expected < 0; ++x) {
      const int id = ids[y * w + x];
      if (id < 1) continue;
      bool solid = true;
      for (int dy = -6; dy <= 6 && solid; ++dy)
        for (int dx = -6; dx <= 6 && solid; ++dx) solid = ids[(y + dy) * w + x + dx] == id;
      if (solid) {
        clickX = x;
        clickY = y;
        expected = id;
      }
    }
  ASSERT_GE(expected, 1) << "no solid part right of the panel";

  test::TempDir dir;
  const fs::path script = dir.path() / "script.txt";
  writeFile(script, "0 pause\n0 seek 0.3\n0 select --layer 5\n");
  // Clicks keep coming until the window closes; each selects the same node.
  const std::string clicks = "for i in $(seq 200); do sleep 0.3; xdotool mousemove " + std::to_string(clickX) + " " +
                             std::to_string(clickY) + " click 1 2>/dev/null || true; done";
  const std::string run = std::string(MHG_DESKTOP_BIN) + " --server " + server.address() +
                          " --client clicker --width 1200 --height 700 --quit-after 120 --script " + script.string() +
                          " & p=$!; (" + clicks + ") & c=$!; wait $p; s=$?; kill $c; exit $s";
  const test::ProcessResult r =
      test::run({"/usr/bin/xvfb-run", "-a", "-s", "-screen 0 1280x800x24", "/bin/sh", "-c", run}, 180);
  ASSERT_EQ(r.exitCode, 0) << r.err;

  grpc::ClientContext ctx;
  v1::ControlState state;
  ASSERT_TRUE(stub->GetState(&ctx, v1::StateRequest(), &state).ok());
  int selected = -2;
  for (const v1::Selection& s : state.selections())
    if (s.client() == "clicker") selected = s.node();
  EXPECT_EQ(selected, expected) << "clicked at " << clickX << "," << clickY;
}
