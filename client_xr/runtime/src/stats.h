#pragma once
// What one instance did, written as JSON to MHG_XR_STATS when it is destroyed.
#include <cstdint>
#include <string>

namespace mhg::xr {

struct Stats {
  uint64_t framesWaited = 0;
  uint64_t framesBegun = 0;
  uint64_t framesDiscarded = 0;
  uint64_t framesEnded = 0;
  uint64_t projectionFrames = 0;  // ended frames with at least one projection layer
  uint64_t imagesCaptured = 0;
  uint64_t hapticPulses = 0;
  uint64_t errorsReturned = 0;    // calls answered with an XR_ERROR_* code
};

// Throws std::runtime_error naming the file when it cannot be written.
void writeStats(const std::string& path, const Stats& stats);

}  // namespace mhg::xr
