#pragma once
// The mhg.v1 gRPC server over one served model: scene download, motion streams (push and
// pull, latest frame wins), commands, state watch, health and reflection. gRPC stays
// behind this interface.
#include <memory>
#include <string>

#include "mhg/control/motion_controller.h"
#include "mhg/cli/logger.h"
#include "mhg/networks/model.h"

namespace mhg::server {

class MotionServer {
 public:
  MotionServer(networks::Model model, Logger log = nullptr);
  ~MotionServer();
  MotionServer(const MotionServer&) = delete;
  MotionServer& operator=(const MotionServer&) = delete;

  // Binds `listen` (HOST:PORT; port 0 picks a free one). False, with the reason, when the
  // address is malformed or in use.
  bool start(const std::string& listen, std::string* error);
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
