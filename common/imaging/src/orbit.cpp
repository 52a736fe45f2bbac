#include "mhg/imaging/orbit.h"

#include <algorithm>
#include <cmath>

namespace mhg {

OrbitView OrbitView::framing(const Vec3& lo, const Vec3& hi, double fovX, int width, int height, double azimuth,
                             double elevation) {
  OrbitView v;
  v.target = 0.5 * (lo + hi);
  v.fovX = fovX;
  v.azimuth = azimuth;
  v.elevation = elevation;
  const double radius = std::max(0.5 * (hi - lo).norm(), 1e-3);
  // The narrower of the two fields of view must hold the bounding sphere, with a margin.
  const double tanY = std::tan(0.5 * fovX) * height / std::max(width, 1);
  const double halfFov = std::min(0.5 * fovX, std::atan(tanY));
  v.distance = 1.1 * radius / std::sin(halfFov);
  return v;
}

Vec3 OrbitView::eye() const {
  return target + distance * Vec3(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                                  std::sin(elevation));
}

Camera OrbitView::camera(int width, int height) const {
  return Camera::lookAt(eye(), target, Vec3::UnitZ(), fovX, width, height);
}

void OrbitView::orbit(double dAzimuth, double dElevation) {
  azimuth = std::remainder(azimuth + dAzimuth, 2.0 * M_PI);
  elevation = std::clamp(elevation + dElevation, -1.55, 1.55);
}

void OrbitView::pan(double dx, double dy) {
  const Camera c = camera(2, 2);
  const Vec3 right = c.R.row(0).transpose(), up = -c.R.row(1).transpose();
  target += distance * (dx * right + dy * up);
}

void OrbitView::zoom(double factor) { distance = std::clamp(distance * factor, 1e-3, 1e6); }

}  // namespace mhg
