#pragma once
// Basic vector and rotation types. Motion is composed in double precision;
// the wire and the Gaussian cloud use float.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mhg {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Vec3f = Eigen::Vector3f;
using Quatf = Eigen::Quaternionf;

}  // namespace mhg
