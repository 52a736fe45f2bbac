// mhg-server: serves a trained model bundle or a built-in scene over gRPC.
#include <signal.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <future>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "mhg/control/journal.h"
#include "mhg/networks/built_in.h"
#include "mhg/scene/format_error.h"
#include "mhg/server/motion_server.h"
#include "mhg/synth/scenes.h"

namespace {

std::string defaultCacheDir() {
  if (const char* x = std::getenv("MHG_CACHE_DIR"); x && *x) return x;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/mhg";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/mhg";
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mhg-server: owns a motion hierarchical Gaussian scene, evaluates every node's local motion, "
               "applies clients' edits and streams per-node transforms over gRPC (mhg.v1)."};
  std::string model, scene = "robot_arm", listen = "127.0.0.1:50051", cache = defaultCacheDir(), logLevel = "info";
  mhg::networks::BuiltInOptions builtIn;
  bool noCache = false;
  auto* modelOpt = app.add_option("--model", model, "serve a trained model bundle (directory)");
  auto* sceneOpt = app.add_option("--scene", scene, "serve a built-in scene: robot_arm, pendulum, branching")
                       ->capture_default_str();
  app.add_option("--seed", builtIn.seed, "seed of the built-in scene")->capture_default_str();
  app.add_option("--gaussians", builtIn.gaussians, "Gaussians in the built-in scene (1000..500000)")
      ->capture_default_str();
  app.add_option("--sh-degree", builtIn.shDegree, "SH degree of the built-in scene (0..3)")->capture_default_str();
  app.add_option("--nodes", builtIn.nodes, "node count of the 'branching' scene (2..1024)")->capture_default_str();
  app.add_option("--fit-steps", builtIn.fitSteps, "optimiser steps when fitting a built-in scene's networks")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--net-width", builtIn.network.width, "node network width (built-in scenes)")->capture_default_str();
  app.add_option("--net-layers", builtIn.network.hiddenLayers, "node network hidden layers (built-in scenes)")
      ->capture_default_str();
  app.add_option("--cache", cache, "where fitted built-in scenes are cached (also $MHG_CACHE_DIR)")
      ->capture_default_str();
  app.add_flag("--no-cache", noCache, "always fit, never read or write the cache");
  std::string saveModel;
  app.add_option("--export", saveModel, "also write the served model as a bundle to this directory");
  app.add_option("--listen", listen, "HOST:PORT to listen on; port 0 picks a free one")->capture_default_str();
  app.add_option("--log-level", logLevel, "trace, debug, info, warn, error")->capture_default_str();
  bool insecure = false;
  app.add_flag("--insecure", insecure,
               "allow --listen on an address other than loopback without TLS or tokens (anyone who reaches the "
               "port can watch and edit)");
  std::string stateDir;
  size_t compactAfter = 10000;
  app.add_option("--journal-compact", compactAfter,
                 "with --state: rewrite the journal as one snapshot after this many edits (0: never)")
      ->capture_default_str();
  app.add_option("--state", stateDir,
                 "folder for the journal of edits: every accepted edit is flushed there before it is acknowledged, "
                 "and replayed at the next start (made when absent)");
  modelOpt->excludes(sceneOpt);
  CLI11_PARSE(app, argc, argv);

  std::string error;
  // Fail before loading or fitting anything.
  if (!mhg::server::MotionServer::checkListenAddress(listen, &error)) {
    std::fprintf(stderr, "mhg-server: %s\n", error.c_str());
    return 3;
  }

  // Plain text and no tokens: safe on this machine only, unless the operator says otherwise.
  const bool exposed = !mhg::server::MotionServer::isLoopback(listen);
  if (exposed && !insecure) {
    std::fprintf(stderr,
                 "mhg-server: refusing to listen on %s: the server has no TLS and no tokens yet, so anyone who "
                 "reaches that address could watch and edit the scene. Listen on 127.0.0.1 (the default), or "
                 "pass --insecure on a network you trust\n",
                 listen.c_str());
    return 3;
  }

  auto logger = spdlog::stderr_color_mt("mhg-server");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(logLevel));
  if (exposed)
    spdlog::warn("--insecure: serving {} in plain text without tokens; anyone who reaches it can watch and edit", listen);
  const mhg::Logger log = [](const std::string& m) { spdlog::info("{}", m); };

  // Signals go to a waiting thread, not to handlers, so shutdown runs as ordinary code.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  mhg::networks::Model served;
  try {
    if (!model.empty()) {
      served = mhg::networks::readModel(model);
      spdlog::info("loaded model bundle {} ('{}': {} Gaussians, {} nodes, {} layers)", model, served.bundle.sceneName,
                   served.bundle.cloud.size(), served.bundle.tree.size(), served.bundle.tree.layerCount());
    } else {
      builtIn.scene = scene;
      builtIn.cacheDir = noCache ? std::string() : cache;
      served = mhg::networks::builtInModel(builtIn, log);
      spdlog::info("built-in scene '{}' (seed {}): {} Gaussians, {} nodes, {} layers", scene, builtIn.seed,
                   served.bundle.cloud.size(), served.bundle.tree.size(), served.bundle.tree.layerCount());
    }
    if (!saveModel.empty()) {
      mhg::networks::writeModel(saveModel, served);
      spdlog::info("exported the model bundle to {}", saveModel);
    }
  } catch (const mhg::FormatError& e) {
    std::fprintf(stderr, "mhg-server: bad model: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mhg-server: %s\n", e.what());
    return 2;
  }

  const mhg::JournalIdentity identity{served.bundle.sceneName, served.bundle.cloud.size(), served.bundle.tree.size()};
  mhg::server::MotionServer server(std::move(served), log);
  std::unique_ptr<mhg::Journal> journal;
  if (!stateDir.empty()) {
    try {
      std::filesystem::create_directories(stateDir);
      journal = std::make_unique<mhg::Journal>((std::filesystem::path(stateDir) / "journal").string(), identity,
                                               server.controller(),
                                               [](const std::string& m) { spdlog::warn("{}", m); }, compactAfter);
      spdlog::info("journal {}: replayed {} edits, state version {}", journal->path(), journal->replayed(),
                   server.controller().state()->version);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mhg-server: %s\n", e.what());
      return 2;
    }
  }
  if (!server.start(listen, &error)) {
    std::fprintf(stderr, "mhg-server: %s\n", error.c_str());
    return 3;
  }
  const std::string host = listen.substr(0, listen.rfind(':'));
  std::printf("listening on %s:%d\n", host.c_str(), server.port());
  std::fflush(stdout);
  spdlog::info("serving on {}:{} (health and reflection enabled); Ctrl-C stops", host, server.port());

  int received = 0;
  sigwait(&signals, &received);
  spdlog::info("received {}, shutting down", received == SIGINT ? "SIGINT" : "SIGTERM");
  // Bounded: a stream whose transport never completes must not keep the process alive.
  auto done = std::async(std::launch::async, [&server] { server.shutdown(); });
  if (done.wait_for(std::chrono::seconds(5)) != std::future_status::ready) {
    spdlog::warn("streams did not close within 5 s; exiting anyway");
    spdlog::shutdown();
    std::_Exit(0);
  }
  spdlog::info("stopped");
  return 0;
}
