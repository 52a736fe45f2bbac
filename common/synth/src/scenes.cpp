#include "mhg/synth/scenes.h"

#include <cmath>
#include <stdexcept>

#include "builder.h"
#include "mhg/hierarchy/motion_engine.h"
#include "mhg/math/so3.h"

namespace mhg::synth {
namespace {

using detail::Builder;
using detail::Part;
using detail::Shape;

Shape box(const Vec3& center, const Vec3& half, const Vec3f& color, float checker = 10.0f) {
  return {Shape::Kind::Box, center, half, color, checker};
}
Shape cylinder(const Vec3& center, double radius, double halfHeight, const Vec3f& color, float checker = 10.0f) {
  return {Shape::Kind::Cylinder, center, Vec3(radius, radius, halfHeight), color, checker};
}
Shape sphere(const Vec3& center, double radius, const Vec3f& color, float checker = 12.0f) {
  return {Shape::Kind::Sphere, center, Vec3::Constant(radius), color, checker};
}

// A base on a turntable, four rigid links (yaw, pitch, pitch, roll) and two nc fingers.
SynthScene robotArm(const SynthOptions& o) {
  Builder b(o.seed);
  std::vector<Part> parts;
  const double baseR = b.uniform(0.2, 0.26), baseH = b.uniform(0.1, 0.14);
  Part base;
  base.name = "base";
  base.shapes = {cylinder({0, 0, baseH / 2}, baseR, baseH / 2, b.paletteColor(0))};
  base.joint.axis = Vec3::UnitZ();
  base.joint.amplitude = b.uniform(0.15, 0.35);
  parts.push_back(base);

  const Vec3 axes[4] = {Vec3::UnitZ(), Vec3::UnitY(), Vec3::UnitY(), Vec3::UnitZ()};
  double z = baseH, width = b.uniform(0.09, 0.12);
  for (int i = 0; i < 4; ++i) {
    const double length = b.uniform(0.28, 0.42) * (1.0 - 0.12 * i);
    Part link;
    link.name = "link" + std::to_string(i + 1);
    link.parent = i;
    link.edge = EdgeType::Rigid;
    link.shapes = {box({0, 0, z + length / 2}, {width / 2, width / 2, length / 2}, b.paletteColor(i + 1))};
    if (i == 3)  // the palm the fingers sit on
      link.shapes.push_back(box({0, 0, z + length}, {2.2 * width, width / 2, 0.02}, b.paletteColor(i + 1)));
    link.joint.axis = axes[i];
    link.joint.center = Vec3(0, 0, z);
    link.joint.bias = i == 1 ? b.uniform(0.2, 0.4) : 0.0;
    link.joint.amplitude = (i == 3 ? b.uniform(0.6, 1.1) : b.uniform(0.3, 0.6));
    link.joint.frequency = i % 2 ? 1.0 : 2.0;
    link.joint.phase = b.uniform(0.0, 1.0);
    parts.push_back(link);
    z += length;
    width *= 0.88;
  }
  z += 0.02;
  const double fingerLen = b.uniform(0.14, 0.2), palmHalf = 2.2 * width / 0.88;
  for (int side = 0; side < 2; ++side) {
    const double sign = side ? -1.0 : 1.0;
    Part f;
    f.name = side ? "finger_right" : "finger_left";
    f.parent = 4;
    f.edge = EdgeType::NonRigid;
    const double x = sign * (palmHalf - 0.02);
    f.shapes = {box({x, 0, z + fingerLen / 2}, {0.018, 0.03, fingerLen / 2}, b.paletteColor(5 + side), 24.0f)};
    f.joint.axis = Vec3(0, sign, 0);
    f.joint.center = Vec3(x, 0, z);
    f.joint.bias = 0.15;
    f.joint.amplitude = b.uniform(0.2, 0.35);
    f.joint.frequency = 2.0;
    f.joint.perturbation = Vec3(sign * 0.01, 0, 0.008);
    f.bendLength = fingerLen;
    parts.push_back(f);
  }
  return b.build("robot_arm", std::move(parts), o, 4.0, 0.3);
}

// A stand with a swinging pendulum (rod and spinning bob, rc) and a ball thrown past it (uc).
SynthScene pendulum(const SynthOptions& o) {
  Builder b(o.seed);
  std::vector<Part> parts;
  const double height = b.uniform(1.1, 1.3);
  Part stand;
  stand.name = "stand";
  const Vec3f standColor = b.paletteColor(0);
  stand.shapes = {box({-0.6, 0, 0.02}, {0.18, 0.18, 0.02}, standColor), box({-0.6, 0, height / 2}, {0.04, 0.04, height / 2}, standColor),
                  box({-0.3, 0, height}, {0.3, 0.04, 0.04}, standColor)};
  parts.push_back(stand);

  const double rodLen = b.uniform(0.55, 0.75);
  Part rod;
  rod.name = "rod";
  rod.parent = 0;
  rod.edge = EdgeType::Rigid;
  rod.shapes = {box({0, 0, height - rodLen / 2}, {0.015, 0.015, rodLen / 2}, b.paletteColor(1), 30.0f)};
  rod.joint.axis = Vec3::UnitX();
  rod.joint.center = Vec3(0, 0, height - 0.04);
  rod.joint.amplitude = b.uniform(0.5, 0.8);
  parts.push_back(rod);

  const double bobR = b.uniform(0.1, 0.14);
  Part bob;
  bob.name = "bob";
  bob.parent = 1;
  bob.edge = EdgeType::Rigid;
  const Vec3 bobCenter(0, 0, height - rodLen - bobR * 0.8);
  bob.shapes = {sphere(bobCenter, bobR, b.paletteColor(2))};
  bob.joint.axis = Vec3::UnitZ();
  bob.joint.center = bobCenter;
  bob.joint.amplitude = 0.6;
  bob.joint.frequency = 2.0;
  parts.push_back(bob);

  Part ball;
  ball.name = "ball";
  ball.parent = 0;
  ball.edge = EdgeType::Unconstrained;
  const Vec3 ballCenter(-1.1, b.uniform(0.35, 0.5), 0.3);
  ball.shapes = {sphere(ballCenter, b.uniform(0.07, 0.09), b.paletteColor(3), 40.0f)};
  ball.joint.axis = Vec3(0.3, 1.0, 0.2).normalized();
  ball.joint.rate = 4.0 * 3.141592653589793;
  ball.joint.center = ballCenter;
  ball.joint.velocity = Vec3(b.uniform(1.9, 2.3), -0.5, 2.6);
  ball.joint.gravity = Vec3(0, 0, -5.2);
  parts.push_back(ball);
  return b.build("pendulum", std::move(parts), o, 3.0, 0.0);
}

// A random articulated tree of `nodes` segments (mostly rc, some nc and uc): a stress scene.
SynthScene branching(const SynthOptions& o) {
  if (o.nodes < 2 || o.nodes > 1024) throw std::invalid_argument("branching needs --nodes in 2..1024");
  Builder b(o.seed);
  struct Segment {
    Vec3 tip;
    Vec3 dir;
    int layer;
  };
  std::vector<Segment> segments;
  std::vector<Part> parts;
  Part root;
  root.name = "trunk";
  root.shapes = {cylinder({0, 0, 0.05}, 0.25, 0.05, b.paletteColor(0))};
  root.joint.amplitude = 0.2;
  parts.push_back(root);
  segments.push_back({Vec3(0, 0, 0.1), Vec3::UnitZ(), 0});
  for (int i = 1; i < o.nodes; ++i) {
    // Prefer recent segments so the tree grows deep as well as wide.
    const int lo = std::max(0, i - 8);
    const int parent = static_cast<int>(b.uniform(lo, i - 1e-9));
    const Segment& ps = segments[parent];
    Vec3 dir = (ps.dir + Vec3(b.uniform(-0.8, 0.8), b.uniform(-0.8, 0.8), b.uniform(0.0, 0.6))).normalized();
    const double length = 0.3 * std::pow(0.9, ps.layer + 1);
    const Vec3 start = ps.tip;
    const Vec3 mid = start + 0.5 * length * dir;
    Part p;
    p.name = "segment" + std::to_string(i);
    p.parent = parent;
    const double roll = b.uniform(0.0, 1.0);
    p.edge = roll < 0.8 ? EdgeType::Rigid : (roll < 0.9 ? EdgeType::NonRigid : EdgeType::Unconstrained);
    const Vec3 half(0.02, 0.02, 0.5 * length);
    // Boxes are axis-aligned in canonical space: approximate the segment by a box around its mid point.
    p.shapes = {box(mid, half.cwiseMax(0.5 * length * dir.cwiseAbs()), b.paletteColor(i))};
    p.joint.axis = dir.cross(Vec3(b.uniform(-1, 1), b.uniform(-1, 1), b.uniform(-1, 1))).normalized();
    p.joint.center = p.edge == EdgeType::Unconstrained ? mid : start;
    p.joint.amplitude = b.uniform(0.1, 0.5);
    p.joint.frequency = b.uniform(0, 1) < 0.5 ? 1.0 : 2.0;
    p.joint.phase = b.uniform(0.0, 1.0);
    if (p.edge == EdgeType::Unconstrained) p.joint.transAmplitude = Vec3(0, 0, 0.05);
    if (p.edge == EdgeType::NonRigid) p.joint.perturbation = 0.01 * dir;
    parts.push_back(p);
    segments.push_back({start + length * dir, dir, ps.layer + 1});
  }
  return b.build("branching", std::move(parts), o, 4.0, 0.0);
}

}  // namespace

std::vector<std::string> sceneNames() { return {"robot_arm", "pendulum", "branching"}; }

SynthScene makeScene(const std::string& name, const SynthOptions& o) {
  if (o.gaussians < 1000 || o.gaussians > 500000)
    throw std::invalid_argument("Gaussian count " + std::to_string(o.gaussians) + " is outside 1000..500000");
  if (o.shDegree < 0 || o.shDegree > 3) throw std::invalid_argument("SH degree must be in 0..3");
  if (name == "robot_arm") return robotArm(o);
  if (name == "pendulum") return pendulum(o);
  if (name == "branching") return branching(o);
  std::string known;
  for (const std::string& n : sceneNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown scene '" + name + "' (built-in scenes: " + known + ")");
}

ModelBundle toBundle(const SynthScene& s) {
  ModelBundle b;
  b.sceneName = s.name;
  b.duration = s.duration;
  b.boundsMin = s.boundsMin;
  b.boundsMax = s.boundsMax;
  b.tree = s.tree;
  b.cloud = s.cloud;
  b.normalization = InputNormalization::forBox(s.boundsMin, s.boundsMax);
  b.ranges.position = s.extent();
  double T = 0;
  for (int k = 0; k <= 50; ++k) T = std::max(T, largestDisplacement(s.cloud, s.groundTruthPositions(k / 50.0)));
  b.ranges.translation = std::max(1e-6, T);
  return b;
}

GaussianCloud SynthScene::posedCloud(double t) const {
  auto treePtr = std::make_shared<const MotionTree>(tree);
  MotionEngine engine(treePtr, motion);
  ControlState state;
  state.nodes.resize(tree.size());
  MotionFrame frame;
  engine.evaluate(t, state, &frame);
  const double bend = std::sin(6.283185307179586 * t);
  GaussianCloud out = cloud;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const int n = cloud.nodeIds[i];
    Vec3 x = cloud.position(i).cast<double>();
    const float* r = &cloud.rotations[4 * i];
    Quat q = Quat(r[0], r[1], r[2], r[3]).normalized();
    if (bendWeight[i] != 0.0f) {
      const JointMotion& j = motion->joints()[n];
      const Quat b = so3::exp(j.axis * (bendWeight[i] * bend));
      x = j.center + b * (x - j.center);
      q = b * q;
    }
    const Rigid& g = frame.nodes[n].global;
    out.setPosition(i, g.apply(x).cast<float>());
    out.setRotation(i, (g.q * q).cast<float>());
  }
  return out;
}

std::vector<Vec3f> SynthScene::groundTruthPositions(double t) const {
  const GaussianCloud posed = posedCloud(t);
  std::vector<Vec3f> out(posed.size());
  for (size_t i = 0; i < posed.size(); ++i) out[i] = posed.position(i);
  return out;
}

}  // namespace mhg::synth
