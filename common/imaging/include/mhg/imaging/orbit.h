#pragma once
// An orbit camera as in common 3D tools: it circles a target point (z up) at a distance,
// turns with azimuth/elevation, pans the target in the view plane and zooms by distance.
#include "mhg/imaging/camera.h"

namespace mhg {

struct OrbitView {
  Vec3 target = Vec3::Zero();
  double distance = 5.0;
  double azimuth = 0.0;    // radians about +z
  double elevation = 0.3;  // radians above the xy plane, within (-pi/2, pi/2)
  double fovX = 0.8;       // horizontal field of view, radians

  // Frames the axis-aligned box [lo, hi] for an image of width x height.
  static OrbitView framing(const Vec3& lo, const Vec3& hi, double fovX, int width, int height, double azimuth = 0.6,
                           double elevation = 0.35);

  Vec3 eye() const;
  Camera camera(int width, int height) const;
  // Turn by (dAzimuth, dElevation) radians; elevation stays clear of the poles.
  void orbit(double dAzimuth, double dElevation);
  // Move the target by (dx, dy) in units of the distance, along the view's right and up.
  void pan(double dx, double dy);
  // Scale the distance by `factor` (< 1 comes closer), kept positive.
  void zoom(double factor);
};

}  // namespace mhg
