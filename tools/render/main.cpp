// mhg-render: a headless CPU client. Downloads the scene from an mhg-server, asks for frames
// and renders them with the reference rasterizer to PNG files.
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "mhg/cli/progress_bar.h"
#include "mhg/net/rpc.h"
#include "mhg/net/security_flags.h"
#include "mhg/wire/convert.h"
#include "mhg/imaging/png.h"
#include "mhg/imaging/orbit.h"
#include "mhg/splat/rasterizer.h"
#include "mhg/v1/motion.grpc.pb.h"

namespace v1 = mhg::v1;

int main(int argc, char** argv) {
  CLI::App app{"mhg-render: render frames of a scene served by mhg-server with the CPU reference rasterizer"};
  std::string server = "127.0.0.1:50051", out = "frames";
  int width = 640, height = 480, frames = 1;
  double start = 0.0, end = 1.0, azimuth = -60.0, elevation = 20.0, distance = 0.0, fov = 40.0;
  bool byNode = false, now = false;
  app.add_option("--server", server, "server address HOST:PORT")->capture_default_str();
  app.add_option("--out", out, "output directory for frame_NNNN.png")->capture_default_str();
  app.add_option("--width", width, "image width")->check(CLI::Range(16, 8192))->capture_default_str();
  app.add_option("--height", height, "image height")->check(CLI::Range(16, 8192))->capture_default_str();
  app.add_option("--frames", frames, "frames evenly spaced from --start to --end")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--start", start, "first scene time")->check(CLI::Range(0.0, 1.0))->capture_default_str();
  app.add_option("--end", end, "last scene time")->check(CLI::Range(0.0, 1.0))->capture_default_str();
  app.add_flag("--now", now, "render the playback clock's current frames instead of fixed times");
  app.add_option("--azimuth", azimuth, "camera azimuth around the scene, degrees")->capture_default_str();
  app.add_option("--elevation", elevation, "camera elevation, degrees")->check(CLI::Range(-89.0, 89.0))->capture_default_str();
  app.add_option("--distance", distance, "camera distance (0: fit the scene)")->check(CLI::NonNegativeNumber);
  app.add_option("--fov", fov, "horizontal field of view, degrees")->check(CLI::Range(5.0, 150.0))->capture_default_str();
  app.add_flag("--colour-by-node,--color-by-node", byNode, "paint each Gaussian in its node's colour");
  mhg::net::SecurityFlags securityFlags;
  mhg::net::addSecurityFlags(app, &securityFlags);
  CLI11_PARSE(app, argc, argv);

  mhg::net::ClientSecurity security;
  try {
    security = mhg::net::loadClientSecurity(securityFlags);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "mhg-render: %s\n", e.what());
    return 1;
  }
  auto channel = mhg::net::openChannel(server, security);
  std::string why;
  if (!mhg::net::waitConnected(channel, 5.0, security, &why)) {
    std::fprintf(stderr, "mhg-render: cannot reach mhg-server at %s (%s)\n", server.c_str(), why.c_str());
    return 1;
  }
  auto stub = v1::MotionService::NewStub(channel);
  mhg::net::RemoteScene scene;
  grpc::ClientContext downloadContext;
  std::optional<mhg::cli::ProgressBar> bar;
  const grpc::Status downloaded = mhg::net::downloadScene(*stub, &downloadContext, &scene, [&](size_t got, size_t total) {
    if (!bar) bar.emplace("downloading the scene", total, "Gaussians");
    bar->update(got);
  });
  bar.reset();
  if (!downloaded.ok()) {
    std::fprintf(stderr, "mhg-render: scene download failed: %s\n", mhg::net::describeFailure(downloaded, security).c_str());
    return 1;
  }
  if (byNode) scene.cloud.paintByNode(scene.tree.colors());

  // An orbit camera around the scene bounds, z up.
  mhg::OrbitView view = mhg::OrbitView::framing(scene.boundsMin, scene.boundsMax, fov * M_PI / 180.0, width, height,
                                                              azimuth * M_PI / 180.0, elevation * M_PI / 180.0);
  if (distance > 0) view.distance = distance;
  const mhg::Camera camera = view.camera(width, height);

  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::fprintf(stderr, "mhg-render: cannot create %s: %s\n", out.c_str(), ec.message().c_str());
    return 1;
  }
  mhg::splat::RenderOptions options;
  options.background = mhg::Vec3f(1, 1, 1);
  for (int f = 0; f < frames; ++f) {
    v1::FrameRequest request;
    if (!now) request.set_time(frames > 1 ? start + (end - start) * f / (frames - 1) : start);
    v1::MotionFrame msg;
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    const grpc::Status s = stub->GetFrame(&ctx, request, &msg);
    mhg::MotionFrame frame;
    if (!s.ok() || !mhg::wire::decodeFrame(msg, &frame)) {
      std::fprintf(stderr, "mhg-render: frame request failed: %s\n",
                   s.ok() ? "a malformed frame" : mhg::net::describeFailure(s, security).c_str());
      return 1;
    }
    std::vector<mhg::Rigid> transforms;
    for (const mhg::NodeFrame& n : frame.nodes) transforms.push_back(n.global);
    const mhg::Image image = mhg::splat::render(scene.cloud, camera, options, &transforms);
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04d.png", f);
    const std::string path = (std::filesystem::path(out) / name).string();
    try {
      mhg::writePng(path, image);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mhg-render: %s\n", e.what());
      return 1;
    }
    std::printf("%s time %.4f version %llu\n", path.c_str(), frame.time, static_cast<unsigned long long>(frame.version));
  }
  return 0;
}
