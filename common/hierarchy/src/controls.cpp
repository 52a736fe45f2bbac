#include "mhg/hierarchy/controls.h"

#include <algorithm>
#include <cmath>

namespace mhg {

const char* freezeModeName(FreezeMode m) {
  switch (m) {
    case FreezeMode::None: return "none";
    case FreezeMode::Rest: return "rest";
    case FreezeMode::Hold: return "hold";
  }
  return "?";
}

bool NodeControls::isDefault() const {
  return freeze == FreezeMode::None && offsetRot.isZero(0) && offsetPivot.isZero(0) && offsetTrans.isZero(0) &&
         scaleRot == 1.0 && scaleTrans == 1.0 && warp.speed == 1.0 && warp.delay == 0.0 && !warp.hold;
}

double wrapTime(double t, bool loop) {
  if (!loop) return std::clamp(t, 0.0, 1.0);
  double w = t - std::floor(t);
  return w >= 1.0 ? 0.0 : w;
}

double playbackTime(const Playback& p, double wall, double duration) {
  double t = p.anchorTime;
  if (p.playing && duration > 0.0) t += p.speed * (wall - p.anchorWall) / duration;
  return wrapTime(t, p.loop);
}

double nodeTime(const TimeWarp& w, double t, bool loop) {
  if (w.hold) return *w.hold;
  return wrapTime(w.speed * (t - w.delay), loop);
}

}  // namespace mhg
