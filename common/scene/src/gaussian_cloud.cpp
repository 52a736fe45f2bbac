#include "mhg/scene/gaussian_cloud.h"

#include <algorithm>

#include <cmath>

namespace mhg {

void GaussianCloud::resize(size_t n, int degree) {
  shDegree = degree;
  positions.resize(3 * n);
  fDc.resize(3 * n);
  fRest.assign(n * restPerGaussian(), 0.0f);
  opacity.resize(n);
  scales.resize(3 * n);
  rotations.resize(4 * n);
  nodeIds.resize(n, 0);
}

void GaussianCloud::setPosition(size_t i, const Vec3f& p) {
  for (int k = 0; k < 3; ++k) positions[3 * i + k] = p[k];
}

void GaussianCloud::bounds(Vec3* lo, Vec3* hi) const {
  *lo = *hi = size() ? Vec3(position(0).cast<double>()) : Vec3::Zero();
  for (size_t i = 1; i < size(); ++i) {
    *lo = lo->cwiseMin(position(i).cast<double>());
    *hi = hi->cwiseMax(position(i).cast<double>());
  }
}

void GaussianCloud::paintByNode(const std::vector<Vec3f>& colourOfNode) {
  for (size_t i = 0; i < size(); ++i) setBaseColor(i, colourOfNode.at(static_cast<size_t>(nodeIds[i])));
  std::fill(fRest.begin(), fRest.end(), 0.0f);
}

void GaussianCloud::setBaseColor(size_t i, const Vec3f& rgb) {
  for (int k = 0; k < 3; ++k) fDc[3 * i + k] = (rgb[k] - 0.5f) / kShC0;
}

void GaussianCloud::setScale(size_t i, const Vec3f& s) {
  for (int k = 0; k < 3; ++k) scales[3 * i + k] = std::log(s[k]);
}

void GaussianCloud::setRotation(size_t i, const Quatf& q) {
  rotations[4 * i + 0] = q.w();
  rotations[4 * i + 1] = q.x();
  rotations[4 * i + 2] = q.y();
  rotations[4 * i + 3] = q.z();
}

void GaussianCloud::setOpacity(size_t i, float alpha) { opacity[i] = std::log(alpha / (1.0f - alpha)); }

std::string GaussianCloud::validate() const {
  const size_t n = size();
  if (shDegree < 0 || shDegree > 3) return "SH degree " + std::to_string(shDegree) + " is not in 0..3";
  if (positions.size() != 3 * n || fDc.size() != 3 * n || scales.size() != 3 * n ||
      rotations.size() != 4 * n || nodeIds.size() != n || fRest.size() != n * restPerGaussian())
    return "attribute arrays disagree on the Gaussian count";
  auto finite = [](const std::vector<float>& v) {
    for (float f : v)
      if (!std::isfinite(f)) return false;
    return true;
  };
  if (!finite(positions) || !finite(fDc) || !finite(fRest) || !finite(opacity) || !finite(scales) ||
      !finite(rotations))
    return "non-finite attribute value";
  for (size_t i = 0; i < n; ++i) {
    const float* q = &rotations[4 * i];
    if (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] < 1e-20f)
      return "Gaussian " + std::to_string(i) + " has a zero rotation quaternion";
    if (nodeIds[i] < 0) return "Gaussian " + std::to_string(i) + " has a negative node_id";
  }
  return {};
}

}  // namespace mhg
