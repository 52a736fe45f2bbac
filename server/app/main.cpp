// mhg-server: serves a trained model bundle or a built-in scene over gRPC.
#include <fcntl.h>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <future>
#include <iostream>

#include "mhg/auth/auth_file.h"
#include "mhg/control/journal.h"
#include "mhg/networks/built_in.h"
#include "mhg/scene/format_error.h"
#include "mhg/server/motion_server.h"
#include "mhg/server/served_precision.h"
#include "mhg/synth/scenes.h"
#include "mhg/tls/digest.h"
#include "mhg/tls/pem.h"

namespace {

std::string defaultCacheDir() {
  if (const char* x = std::getenv("MHG_CACHE_DIR"); x && *x) return x;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/mhg";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/mhg";
  return {};
}

// --add-token: a new random token for `name`, its hash appended to the auth file and the token
// written to a file of its own; both readable by this user only.
int addTokenTo(const std::string& authFile, const std::string& name, const std::string& roleName,
               const std::string& tokenOut) {
  if (authFile.empty() || tokenOut.empty()) {
    std::fprintf(stderr, "mhg-server: --add-token needs --auth FILE and --token-out FILE\n");
    return 2;
  }
  mhg::auth::Role role{};
  mhg::auth::parseRole(roleName, &role);
  try {
    mhg::auth::checkName(name);
    mhg::auth::AuthTable table;
    if (std::filesystem::exists(authFile)) table = mhg::auth::AuthTable::read(authFile);
    if (table.named(name)) throw std::invalid_argument(authFile + ": '" + name + "' has a token already");
    const std::string token = mhg::tls::randomToken();
    const std::string line = mhg::auth::authLine(name, role, token);
    const auto writeSecret = [](const std::string& file, const std::string& text, int flags) {
      const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | flags, 0600);
      if (fd < 0) throw std::invalid_argument(file + ": cannot be written: " + std::strerror(errno));
      const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) && ::fsync(fd) == 0;
      ::close(fd);
      if (!ok) throw std::invalid_argument(file + ": cannot be written: " + std::strerror(errno));
    };
    writeSecret(tokenOut, token + "\n", O_EXCL);  // never over an existing file
    writeSecret(authFile, line + "\n", O_APPEND);
    std::printf("%s: %s %s (send SIGHUP to a running server to take it in); the token is in %s\n", authFile.c_str(),
                name.c_str(), roleName.c_str(), tokenOut.c_str());
    return 0;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "mhg-server: %s\n", e.what());
    return 2;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mhg-server: owns a motion hierarchical Gaussian scene, evaluates every node's local motion, "
      "applies clients' edits and streams per-node transforms over gRPC (mhg.v1)."};
  std::string model, scene = "robot_arm", listen = "127.0.0.1:50051", cache = defaultCacheDir(), logLevel = "info";
  mhg::networks::BuiltInOptions builtIn;
  bool noCache = false;
  auto* modelOpt = app.add_option("--model", model, "serve a trained model bundle (directory)");
  auto* sceneOpt =
      app.add_option("--scene", scene, "serve a built-in scene: robot_arm, pendulum, branching")->capture_default_str();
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
  std::string weights = "float16";
  app.add_option("--weights", weights,
                 "precision the node networks are served in: float16 (half the bytes a motion step reads: about 2x "
                 "the nodes a core serves; used only where the served motion stays within 0.25 degrees and 1e-3 of "
                 "the scene's size of float32's, measured at load, else float32), or float32 (the trained weights, "
                 "exactly)")
      ->check(CLI::IsMember({"float32", "float16"}))
      ->capture_default_str();
  std::string saveModel;
  app.add_option("--export", saveModel, "also write the served model as a bundle to this directory");
  app.add_option("--listen", listen, "HOST:PORT to listen on; port 0 picks a free one")->capture_default_str();
  app.add_option("--log-level", logLevel, "trace, debug, info, warn, error")->capture_default_str();
  bool insecure = false;
  app.add_flag("--insecure", insecure,
               "allow --listen on an address other than loopback without both TLS and tokens (anyone who reaches "
               "the port could watch, or edit)");
  std::string tlsCert, tlsKey, tlsClientCa;
  app.add_option("--tls-cert", tlsCert, "PEM certificate (chain) of this server: serve TLS only")->group("Security");
  app.add_option("--tls-key", tlsKey, "PEM private key of --tls-cert")->group("Security");
  app.add_option("--tls-client-ca", tlsClientCa,
                 "PEM CA certificates: clients must show a certificate one of them signed (mutual TLS)")
      ->group("Security");
  std::string authFile, addToken, addRole = "viewer", tokenOut;
  app.add_option("--auth", authFile,
                 "file of access tokens (NAME ROLE SHA256 lines; see --add-token): every call needs one; re-read on "
                 "SIGHUP")
      ->group("Security");
  app.add_option("--add-token", addToken,
                 "make a new token for NAME: its line goes into --auth, the token itself into --token-out; then exit")
      ->group("Security");
  app.add_option("--role", addRole, "with --add-token: viewer, editor or admin")
      ->check(CLI::IsMember({"viewer", "editor", "admin"}))
      ->capture_default_str()
      ->group("Security");
  app.add_option("--token-out", tokenOut, "with --add-token: the file the new token is written to (mode 0600)")
      ->group("Security");
  mhg::server::ServeOptions serve;
  const char* limitsGroup = "Limits";
  app.add_option("--max-streams-per-client", serve.limits.streamsPerClient,
                 "motion, state and download streams one client may hold at once")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str()
      ->group(limitsGroup);
  app.add_option("--max-clients", serve.limits.maxClients, "clients holding streams at once, in all")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str()
      ->group(limitsGroup);
  app.add_option("--command-rate", serve.limits.commandRate, "commands per second one client may send, sustained")
      ->check(CLI::Range(0.01, 1e6))
      ->capture_default_str()
      ->group(limitsGroup);
  app.add_option("--command-burst", serve.limits.commandBurst, "commands one client may send at once after a pause")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str()
      ->group(limitsGroup);
  app.add_option("--max-request-bytes", serve.maxRequestBytes, "largest request message accepted")
      ->check(CLI::Range(256, 64 << 20))
      ->capture_default_str()
      ->group(limitsGroup);
  app.add_option("--keepalive", serve.keepaliveSeconds,
                 "seconds between pings of an idle connection; one unanswered for --keepalive-timeout is dropped")
      ->check(CLI::Range(1.0, 86400.0))
      ->capture_default_str()
      ->group(limitsGroup);
  app.add_option("--keepalive-timeout", serve.keepaliveTimeoutSeconds, "seconds a ping may go unanswered")
      ->check(CLI::Range(1.0, 3600.0))
      ->capture_default_str()
      ->group(limitsGroup);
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

  if (!addToken.empty()) return addTokenTo(authFile, addToken, addRole, tokenOut);

  std::string error;
  // Fail before loading or fitting anything.
  if (!mhg::server::MotionServer::checkListenAddress(listen, &error)) {
    std::fprintf(stderr, "mhg-server: %s\n", error.c_str());
    return 3;
  }

  serve.listen = listen;
  try {
    serve.tls = mhg::tls::loadServerFiles(tlsCert, tlsKey, tlsClientCa);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "mhg-server: %s\n", e.what());
    return 2;
  }
  if (!authFile.empty()) {
    try {
      serve.auth = mhg::auth::AuthTable::read(authFile);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "mhg-server: %s\n", e.what());
      return 2;
    }
  }
  const bool tls = !serve.tls.identity.empty();
  const bool tokens = serve.auth.has_value();

  // Without both TLS and tokens: safe on this machine only, unless the operator says otherwise.
  const bool exposed = !mhg::server::MotionServer::isLoopback(listen);
  const std::string missing = !tls && !tokens ? "TLS and tokens" : !tls ? "TLS" : "tokens";
  if (exposed && !(tls && tokens) && !insecure) {
    std::fprintf(stderr,
                 "mhg-server: refusing to listen on %s without %s: anyone who reaches that address could watch the "
                 "scene%s. Listen on 127.0.0.1 (the default), give --tls-cert/--tls-key and --auth, or pass "
                 "--insecure on a network you trust\n",
                 listen.c_str(), missing.c_str(), tokens ? " (and read its traffic)" : " and edit it");
    return 3;
  }

  auto logger = spdlog::stderr_color_mt("mhg-server");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(logLevel));
  if (exposed && !(tls && tokens))
    spdlog::warn("--insecure: serving {} without {}; anyone who reaches it can watch{}", listen, missing,
                 tokens ? " (and read its traffic)" : " and edit");
  if (tls)
    spdlog::info("TLS: {}{}", mhg::tls::describe(serve.tls.identity.certPem),
                 serve.tls.clientCaPem.empty() ? "" : "; clients need a certificate from " + tlsClientCa);
  const mhg::Logger log = [](const std::string& m) { spdlog::info("{}", m); };

  // Signals go to a waiting thread, not to handlers, so shutdown runs as ordinary code.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGHUP);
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
    mhg::WeightPrecision precision = mhg::WeightPrecision::Float32;
    mhg::server::parsePrecision(weights, &precision);
    const mhg::server::ServedPrecision p = mhg::server::choosePrecision(served.bundle.tree, served.networks, precision);
    served.networks = p.networks;
    spdlog::info("{}", p.summary);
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
                                               server.controller(), [](const std::string& m) { spdlog::warn("{}", m); },
                                               compactAfter);
      spdlog::info("journal {}: replayed {} edits, state version {}", journal->path(), journal->replayed(),
                   server.controller().state()->version);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mhg-server: %s\n", e.what());
      return 2;
    }
  }
  if (!server.start(serve, &error)) {
    std::fprintf(stderr, "mhg-server: %s\n", error.c_str());
    return 3;
  }
  const std::string host = listen.substr(0, listen.rfind(':'));
  std::printf("listening on %s:%d\n", host.c_str(), server.port());
  std::fflush(stdout);
  spdlog::info("serving on {}:{}{} (health and reflection enabled); Ctrl-C stops", host, server.port(),
               tls ? " with TLS" : " in plain text");

  if (tokens) spdlog::info("tokens: {} from {}; every call needs one", serve.auth->size(), authFile);
  int received = 0;
  while (sigwait(&signals, &received) == 0 && received == SIGHUP) {
    if (!tokens) {
      spdlog::info("SIGHUP: no --auth file to re-read");
      continue;
    }
    try {
      mhg::auth::AuthTable table = mhg::auth::AuthTable::read(authFile);
      const size_t count = table.size();
      const int ended = server.reloadAuth(std::move(table));
      spdlog::info("SIGHUP: re-read {}: {} tokens; ended {} streams of revoked tokens", authFile, count, ended);
    } catch (const std::invalid_argument& e) {
      spdlog::error("SIGHUP: {}; the tokens stay as they were", e.what());
    }
  }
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
