#pragma once
// Turns part descriptions (shapes, joint motion, node data) into a SynthScene: allocates
// Gaussians by surface area, samples textured surfaces, fills anchors and bounds.
#include <random>

#include "mhg/synth/scenes.h"

namespace mhg::synth::detail {

struct Shape {
  enum class Kind { Box, Cylinder, Sphere } kind = Kind::Box;
  Vec3 center = Vec3::Zero();
  Vec3 half = Vec3::Ones();  // box: half extents; cylinder: (radius, radius, half height); sphere: radius in x
  Vec3f color = Vec3f::Ones();
  float checker = 8.0f;  // texture frequency (cells per unit length)
};

struct Part {
  std::string name;
  int parent = -1;
  EdgeType edge = EdgeType::Root;
  JointMotion joint;
  std::vector<Shape> shapes;
  // nc parts only: bend about `joint.axis` through joint.center, weight (s/length)^2 where
  // s is the distance from the joint along `bendDirection`.
  double bendLength = 0.0;
  Vec3 bendDirection = Vec3::UnitZ();
};

class Builder {
 public:
  explicit Builder(unsigned seed) : rng_(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  Vec3f paletteColor(int index);
  // Assembles the scene; `bendAmplitude` is the peak bend angle of nc parts (radians).
  SynthScene build(const std::string& name, std::vector<Part> parts, const SynthOptions& options,
                   double duration, double bendAmplitude);

 private:
  std::mt19937 rng_;
};

}  // namespace mhg::synth::detail
