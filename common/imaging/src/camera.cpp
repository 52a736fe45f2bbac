#include "mhg/imaging/camera.h"

#include <cmath>

namespace mhg {
namespace {

// Square pixels, principal point at the image centre.
Camera intrinsics(double fovX, int width, int height) {
  Camera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.5 * width / std::tan(0.5 * fovX);
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  return c;
}

}  // namespace

Camera Camera::fromBlender(const Eigen::Matrix4d& c2w, double angleX, int width, int height) {
  Camera c = intrinsics(angleX, width, height);
  // OpenGL camera axes (x right, y up, z back) to ours (x right, y down, z forward).
  Mat3 rotation = c2w.block<3, 3>(0, 0);
  rotation.col(1) *= -1.0;
  rotation.col(2) *= -1.0;
  const Vec3 centre = c2w.block<3, 1>(0, 3);
  c.R = rotation.transpose();
  c.t = -(c.R * centre);
  return c;
}

Eigen::Matrix4d Camera::toBlender() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  Mat3 rotation = R.transpose();
  rotation.col(1) *= -1.0;
  rotation.col(2) *= -1.0;
  m.block<3, 3>(0, 0) = rotation;
  m.block<3, 1>(0, 3) = position();
  return m;
}

Camera Camera::lookAt(const Vec3& eye, const Vec3& target, const Vec3& up, double fovX, int width, int height) {
  const Vec3 forward = (target - eye).normalized();
  const Vec3 right = forward.cross(up).normalized();
  const Vec3 down = forward.cross(right);
  Camera c = intrinsics(fovX, width, height);
  c.R.row(0) = right.transpose();
  c.R.row(1) = down.transpose();
  c.R.row(2) = forward.transpose();
  c.t = -(c.R * eye);
  return c;
}

}  // namespace mhg
