#pragma once
// The headset the runtime pretends to be: one HMD, stereo views of MHG_XR_VIEW_SIZE with a
// real headset's asymmetric field of view (wider outward than inward, a little more down than
// up, square pixels), eyes 63 mm apart.
#include <openxr/openxr.h>

#include <cmath>

#include "mhg/xr_runtime/settings.h"

namespace mhg::xr {

inline constexpr float kEyeSeparation = 0.063f;
inline constexpr uint32_t kMaxViewSize = 4096;

// The field of view of eye 0 (left) or 1 (right).
inline XrFovf eyeFov(const Settings& s, uint32_t eye) {
  const float outward = std::atan(1.0f), inward = std::atan(0.84f);  // 45 and 40 degrees
  const float spanX = std::tan(outward) + std::tan(inward);
  const float spanY = spanX * float(s.viewHeight) / float(s.viewWidth);
  XrFovf f;
  f.angleLeft = -(eye == 0 ? outward : inward);
  f.angleRight = eye == 0 ? inward : outward;
  f.angleUp = std::atan(0.47f * spanY);
  f.angleDown = -std::atan(0.53f * spanY);
  return f;
}

}  // namespace mhg::xr
