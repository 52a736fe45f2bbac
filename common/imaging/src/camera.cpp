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

// The extrinsics from a camera-to-world pose in OpenGL camera axes (x right, y up, z back),
// turned to ours (x right, y down, z forward).
void setOpenGlPose(Camera& c, Mat3 rotation, const Vec3& centre) {
  rotation.col(1) *= -1.0;
  rotation.col(2) *= -1.0;
  c.R = rotation.transpose();
  c.t = -(c.R * centre);
}

}  // namespace

Camera Camera::fromBlender(const Eigen::Matrix4d& c2w, double angleX, int width, int height) {
  Camera c = intrinsics(angleX, width, height);
  setOpenGlPose(c, c2w.block<3, 3>(0, 0), c2w.block<3, 1>(0, 3));
  return c;
}

Camera Camera::fromOpenXr(const Quat& orientation, const Vec3& position, double angleLeft, double angleRight,
                          double angleUp, double angleDown, int width, int height) {
  Camera c;
  c.width = width;
  c.height = height;
  c.fx = width / (std::tan(angleRight) - std::tan(angleLeft));
  c.cx = -std::tan(angleLeft) * c.fx;
  // Image rows run down while OpenXR's y runs up: row 0 is the upper edge.
  c.fy = height / (std::tan(angleUp) - std::tan(angleDown));
  c.cy = std::tan(angleUp) * c.fy;
  setOpenGlPose(c, orientation.normalized().toRotationMatrix(), position);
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
