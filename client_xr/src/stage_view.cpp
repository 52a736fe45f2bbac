#include "stage_view.h"

#include <algorithm>
#include <cmath>

namespace mhg::xr {

StageView StageView::fitting(const Vec3& lo, const Vec3& hi, double size, const Vec3& centre) {
  StageView v;
  // Scene z up to stage y up: (x, y, z) -> (x, z, -y).
  v.rotation = Quat(Eigen::AngleAxisd(-M_PI / 2, Vec3::UnitX()));
  const double extent = std::max((hi - lo).maxCoeff(), 1e-9);
  v.scale = size / extent;
  v.position = centre - v.scale * (v.rotation * (0.5 * (lo + hi)));
  return v;
}

void TwoHandGrab::begin(const StageView& view, const Vec3& left, const Vec3& right) {
  start_ = view;
  left0_ = left;
  right0_ = right;
}

StageView TwoHandGrab::update(const Vec3& left, const Vec3& right) const {
  const Vec3 d0 = right0_ - left0_, d1 = right - left;
  const Vec3 mid0 = 0.5 * (left0_ + right0_), mid1 = 0.5 * (left + right);
  const double ratio = d0.norm() > 1e-3 ? std::clamp(d1.norm() / d0.norm(), 0.05, 20.0) : 1.0;
  // The turn of the hand-to-hand line about the vertical (stage y).
  const double yaw = std::atan2(-d1.z(), d1.x()) - std::atan2(-d0.z(), d0.x());
  const Quat turn(Eigen::AngleAxisd(yaw, Vec3::UnitY()));
  StageView v;
  v.rotation = turn * start_.rotation;
  v.scale = start_.scale * ratio;
  // The point of the scene between the hands at the start stays between them.
  v.position = mid1 + ratio * (turn * (start_.position - mid0));
  return v;
}

}  // namespace mhg::xr
