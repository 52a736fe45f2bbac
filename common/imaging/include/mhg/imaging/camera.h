#pragma once
// A pinhole camera in the conventions the rasterizer uses: world-to-camera rotation and
// translation with camera axes x right, y down, z forward; pixel centres at (i + 0.5, j + 0.5).
#include "mhg/math/types.h"

namespace mhg {

struct Camera {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Mat3 R = Mat3::Identity();  // world to camera
  Vec3 t = Vec3::Zero();

  Vec3 toCamera(const Vec3& x) const { return R * x + t; }
  Vec3 position() const { return -(R.transpose() * t); }
  double tanHalfFovX() const { return 0.5 * width / fx; }
  double tanHalfFovY() const { return 0.5 * height / fy; }

  // From a D-NeRF/Blender frame: camera-to-world matrix in OpenGL axes (camera looks down -Z,
  // Y up) and the horizontal field of view camera_angle_x.
  static Camera fromBlender(const Eigen::Matrix4d& cameraToWorld, double cameraAngleX, int width, int height);
  // The inverse: the camera-to-world matrix in OpenGL axes that fromBlender reads.
  Eigen::Matrix4d toBlender() const;
  // Looking from `eye` at `target` with `up` roughly up, horizontal field of view in radians.
  static Camera lookAt(const Vec3& eye, const Vec3& target, const Vec3& up, double fovX, int width, int height);
};

}  // namespace mhg
