#pragma once
// SO(3) exponential and logarithm maps on unit quaternions, accurate near 0 and near pi.
#include "mhg/math/types.h"

namespace mhg::so3 {

// Rotation by the axis-angle vector w (angle |w| in radians).
Quat exp(const Vec3& w);

// Axis-angle vector of q, with angle in [0, pi]. q need not be normalised.
Vec3 log(const Quat& q);

// Log of a rotation matrix (any orthonormal R with det +1).
Vec3 log(const Mat3& R);

// R^s on the geodesic from identity: exp(s * log(R)).
Quat power(const Quat& q, double s);

// Angle of the rotation between a and b, radians in [0, pi].
double angleBetween(const Quat& a, const Quat& b);

// q with w >= 0 (the same rotation; a stable sign for serialisation and comparison).
Quat canonical(const Quat& q);

}  // namespace mhg::so3
