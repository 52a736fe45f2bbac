#pragma once
// Wire requests to motion-model commands. Proto-level problems (a missing mode, an empty
// request) are reported here; value checks are the controller's.
#include <string>
#include <variant>

#include "mhg/hierarchy/commands.h"
#include "mhg/v1/motion.pb.h"

namespace mhg::server {

// Either a command or the reason the request is malformed.
using Parsed = std::variant<Command, std::string>;

Parsed parse(const v1::SelectRequest& r);
Parsed parse(const v1::FreezeRequest& r);
Parsed parse(const v1::OffsetRequest& r);
Parsed parse(const v1::ScaleRequest& r);
Parsed parse(const v1::TimeWarpRequest& r);
Parsed parse(const v1::ResetRequest& r);
Parsed parse(const v1::PlaybackRequest& r);

}  // namespace mhg::server
