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
  // The direction through the image centre as x/z and y/z: 0 for a centred principal point,
  // off 0 for an asymmetric frustum (a headset's eye). The projection's frustum clamp is
  // centred here.
  double frustumCentreX() const { return (0.5 * width - cx) / fx; }
  double frustumCentreY() const { return (0.5 * height - cy) / fy; }

  // From a D-NeRF/Blender frame: camera-to-world matrix in OpenGL axes (camera looks down -Z,
  // Y up) and the horizontal field of view camera_angle_x.
  static Camera fromBlender(const Eigen::Matrix4d& cameraToWorld, double cameraAngleX, int width, int height);
  // The inverse: the camera-to-world matrix in OpenGL axes that fromBlender reads.
  Eigen::Matrix4d toBlender() const;
  // An OpenXR view: the eye's pose in the world (OpenXR axes: x right, y up, looking down -z)
  // and its asymmetric field of view (angles from the view axis, left and down negative).
  static Camera fromOpenXr(const Quat& orientation, const Vec3& position, double angleLeft, double angleRight,
                           double angleUp, double angleDown, int width, int height);
  // Looking from `eye` at `target` with `up` roughly up, horizontal field of view in radians.
  static Camera lookAt(const Vec3& eye, const Vec3& target, const Vec3& up, double fovX, int width, int height);
};

}  // namespace mhg
