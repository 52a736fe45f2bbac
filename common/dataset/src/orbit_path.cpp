#include "mhg/dataset/orbit_path.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mhg/imaging/orbit.h"

namespace mhg::dataset {

Vec3 lookAtPoint(const Split& split) {
  if (split.views.empty()) throw std::invalid_argument("split '" + split.name + "' has no views");
  // Minimises the summed squared distance to the axes, sum |(I - d d^T)(p - c)|^2, plus a
  // faint pull to the origin that decides only when the axes do not (one camera, or all
  // parallel): then it is the point of the axes nearest the origin.
  const double pull = 1e-9 * static_cast<double>(split.views.size());
  Mat3 a = pull * Mat3::Identity();
  Vec3 b = Vec3::Zero();
  for (const View& v : split.views) {
    const Vec3 c = v.camera.position();
    const Vec3 d = v.camera.R.row(2).transpose().normalized();  // the camera's +z, its viewing direction
    const Mat3 m = Mat3::Identity() - d * d.transpose();
    a += m;
    b += m * c;
  }
  return a.ldlt().solve(b);
}

std::vector<Camera> orbitPath(const Split& split, int frames) {
  const Vec3 target = lookAtPoint(split);
  double distance = 0, elevation = 0;
  for (const View& v : split.views) {
    const Vec3 d = v.camera.position() - target;
    distance += d.norm();
    elevation += std::asin(std::clamp(d.z() / std::max(d.norm(), 1e-12), -1.0, 1.0));
  }
  const Vec3 first = split.views.front().camera.position() - target;
  OrbitView orbit;
  orbit.target = target;
  orbit.distance = distance / split.views.size();
  orbit.elevation = elevation / split.views.size();
  orbit.azimuth = std::atan2(first.y(), first.x());
  orbit.fovX = split.cameraAngleX;
  std::vector<Camera> path;
  for (int k = 0; k < frames; ++k) {
    path.push_back(orbit.camera(split.width(), split.height()));
    orbit.orbit(2 * M_PI / frames, 0);
  }
  return path;
}

}  // namespace mhg::dataset
