#pragma once
// What every handler of the service shares.
#include "frame_scheduler.h"
#include "gatekeeper.h"
#include "client_limits.h"
#include "state_broadcaster.h"
#include "mhg/cli/logger.h"
#include "mhg/networks/model.h"

namespace mhg::server {

struct ServiceContext {
  const networks::Model& model;
  MotionController& controller;
  FrameScheduler& scheduler;
  StateBroadcaster& states;
  Gatekeeper& gate;
  Limits& limits;
  Logger log;
};

}  // namespace mhg::server
