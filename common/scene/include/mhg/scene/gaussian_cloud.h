#pragma once
// 3D Gaussians in canonical space, stored as the INRIA 3DGS PLY stores them:
// opacity as a logit, scales as logs, rotation as a w-first quaternion, SH channel-major.
#include <cstdint>
#include <string>
#include <vector>

#include "mhg/math/types.h"

namespace mhg {

constexpr float kShC0 = 0.28209479177387814f;

// Number of SH coefficients per channel for degree d: (d+1)^2.
constexpr int shCoefficients(int degree) { return (degree + 1) * (degree + 1); }

struct GaussianCloud {
  int shDegree = 0;
  std::vector<float> positions;  // 3 per Gaussian
  std::vector<float> fDc;        // 3 per Gaussian
  std::vector<float> fRest;      // 3*((d+1)^2-1) per Gaussian, channel-major
  std::vector<float> opacity;    // 1 per Gaussian (logit)
  std::vector<float> scales;     // 3 per Gaussian (log)
  std::vector<float> rotations;  // 4 per Gaussian (w, x, y, z)
  std::vector<int32_t> nodeIds;  // 1 per Gaussian, the deepest node owning it

  size_t size() const { return opacity.size(); }
  int restPerGaussian() const { return 3 * (shCoefficients(shDegree) - 1); }
  void resize(size_t n, int degree);

  Vec3f position(size_t i) const { return {positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]}; }
  void setPosition(size_t i, const Vec3f& p);
  // Sets the DC term so that the degree-0 colour is rgb (each in [0,1]).
  void setBaseColor(size_t i, const Vec3f& rgb);
  // Every Gaussian in its node's colour, view-independent (higher SH bands cleared): how the
  // hierarchy is shown. `colourOfNode` is indexed by node id.
  void paintByNode(const std::vector<Vec3f>& colourOfNode);
  // The centres' axis-aligned box (both zero for an empty cloud).
  void bounds(Vec3* lo, Vec3* hi) const;
  void setScale(size_t i, const Vec3f& linearScale);
  void setRotation(size_t i, const Quatf& q);
  void setOpacity(size_t i, float alpha);

  // Empty when consistent, else a description of the first problem found.
  std::string validate() const;
};

}  // namespace mhg
