#pragma once
// The mhg.v1 gRPC server over one served model: scene download, motion streams (push and
// pull, latest frame wins), commands, state watch, health and reflection. gRPC stays
// behind this interface.
#include <memory>
#include <optional>
#include <string>

#include "mhg/auth/auth_file.h"
#include "mhg/cli/logger.h"
#include "mhg/control/motion_controller.h"
#include "mhg/networks/model.h"
#include "mhg/tls/pem.h"

namespace mhg::server {

// What one client may hold and send (a client: a token's holder, else a connection).
struct LimitOptions {
  int streamsPerClient = 16;    // motion, state and download streams open at once
  int maxClients = 2048;        // clients holding at least one stream (a thousand headsets and more)
  double commandRate = 200.0;   // commands per second per client, sustained
  double commandBurst = 400.0;  // ... and at once after a quiet spell
};

struct ServeOptions {
  std::string listen = "127.0.0.1:50051";  // HOST:PORT; port 0 picks a free one
  tls::ServerFiles tls;                    // no identity: plain text; a client CA: mutual TLS
  std::optional<auth::AuthTable> auth;     // none: no tokens (every caller may do everything)
  LimitOptions limits;
  int maxRequestBytes = 1 << 20;           // requests are small; a larger one is RESOURCE_EXHAUSTED
  double keepaliveSeconds = 30.0;          // ping an idle connection this often ...
  double keepaliveTimeoutSeconds = 10.0;   // ... and drop it when the answer is this late
};

class MotionServer {
 public:
  MotionServer(networks::Model model, Logger log = nullptr);
  ~MotionServer();
  MotionServer(const MotionServer&) = delete;
  MotionServer& operator=(const MotionServer&) = delete;

  // Binds options.listen. False, with the reason, when the address is malformed or in use.
  bool start(const ServeOptions& options, std::string* error);
  bool usesTls() const;
  // A re-read auth file (SIGHUP): streams of revoked tokens end. Returns how many.
  int reloadAuth(auth::AuthTable table);
  int port() const;
  // Ends every stream and stops serving; idempotent.
  void shutdown();

  // True when `listen` is HOST:PORT with a port in 0..65535; else false with the reason.
  static bool checkListenAddress(const std::string& listen, std::string* error);
  // True when HOST of HOST:PORT is this machine only: localhost, 127.x.x.x or ::1.
  static bool isLoopback(const std::string& listen);

  MotionController& controller();
  const networks::Model& model() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mhg::server
