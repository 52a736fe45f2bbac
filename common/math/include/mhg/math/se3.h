#pragma once
// SE(3) exponential and logarithm: twists xi = (w, v) (rotation vector first) to rigid
// transforms and back, accurate near 0 and near pi.
#include "mhg/math/rigid.h"

namespace mhg::se3 {

using Vec6 = Eigen::Matrix<double, 6, 1>;

Rigid exp(const Vec6& xi);
// The twist with |w| in [0, pi].
Vec6 log(const Rigid& g);

}  // namespace mhg::se3
