#include "mhg/xr_runtime/frame_clock.h"

#include <algorithm>

namespace mhg::xr {

FrameClock::Slot FrameClock::next(int64_t nowNs) {
  const int64_t sinceOrigin = std::max<int64_t>(0, nowNs - origin_);
  const int64_t after = sinceOrigin / period_ + 1;  // the first tick strictly after now
  lastTick_ = std::max(after, lastTick_ + 1);
  const int64_t wake = origin_ + lastTick_ * period_;
  return {wake, wake + period_};
}

}  // namespace mhg::xr
