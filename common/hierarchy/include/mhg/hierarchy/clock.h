#pragma once
// The two clocks mhg reads. Playback and frame deadlines run on the steady clock (monotonic,
// seconds); frame stamps on the wire are wall-clock microseconds, so a client on the same
// host can tell a frame's age.
#include <chrono>
#include <cstdint>

namespace mhg {

inline double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

inline double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

inline int64_t wallMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace mhg
