#pragma once
// What every handler of the service shares.
#include "frame_scheduler.h"
#include "gatekeeper.h"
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
  Logger log;
};

}  // namespace mhg::server
