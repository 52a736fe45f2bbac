#pragma once
// The display's refresh grid: ticks every period from an origin. xrWaitFrame sleeps to the
// first tick after both now and the tick it last returned, and predicts the frame's display one
// period after it wakes. An application that takes 1.5 periods a frame thus wakes every 2
// ticks and sees display times step by 2 periods, as on a real compositor.
#include <cstdint>

namespace mhg::xr {

class FrameClock {
 public:
  FrameClock(int64_t periodNs, int64_t originNs) : period_(periodNs), origin_(originNs) {}

  struct Slot {
    int64_t wakeNs;     // when xrWaitFrame returns
    int64_t displayNs;  // predictedDisplayTime
  };
  Slot next(int64_t nowNs);

  int64_t period() const { return period_; }

 private:
  int64_t period_, origin_;
  int64_t lastTick_ = -1;
};

}  // namespace mhg::xr
