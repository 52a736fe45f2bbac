#include "view_options.h"

#include <cmath>

namespace mhg::desktop {

OrbitView ViewOptions::orbit(const Vec3& lo, const Vec3& hi, int width, int height) const {
  constexpr double kDeg = M_PI / 180.0;
  OrbitView v = OrbitView::framing(lo, hi, fov * kDeg, width, height, azimuth * kDeg, elevation * kDeg);
  if (distance > 0) v.distance = distance;
  return v;
}

}  // namespace mhg::desktop
