#pragma once
// What every handler of the service shares.
#include "frame_scheduler.h"
#include "state_broadcaster.h"
#include "mhg/server/model_store.h"

namespace mhg::server {

struct ServiceContext {
  const ServedModel& model;
  MotionController& controller;
  FrameScheduler& scheduler;
  StateBroadcaster& states;
  Logger log;
};

}  // namespace mhg::server
