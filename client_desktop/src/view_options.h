#pragma once
// How the desktop client looks at the scene, from the command line (both modes).
#include "mhg/math/types.h"
#include "mhg/imaging/orbit.h"
#include "mhg/render/splat_renderer.h"

namespace mhg::desktop {

struct ViewOptions {
  double azimuth = -60.0;   // degrees about +z
  double elevation = 20.0;  // degrees
  double distance = 0.0;    // 0: frame the scene's bounds
  double fov = 40.0;        // horizontal, degrees
  bool colorByNode = false;
  render::RasterPath raster = render::RasterPath::Auto;
  Vec3f background = Vec3f(0.09f, 0.09f, 0.11f);

  OrbitView orbit(const Vec3& lo, const Vec3& hi, int width, int height) const;
};

}  // namespace mhg::desktop
