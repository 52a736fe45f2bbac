#include "builder.h"

#include <cmath>

namespace mhg::synth::detail {
namespace {

constexpr double kPi = 3.141592653589793;

double area(const Shape& s) {
  switch (s.kind) {
    case Shape::Kind::Box:
      return 8.0 * (s.half.x() * s.half.y() + s.half.y() * s.half.z() + s.half.x() * s.half.z());
    case Shape::Kind::Cylinder:
      return 2.0 * kPi * s.half.x() * 2.0 * s.half.z() + 2.0 * kPi * s.half.x() * s.half.x();
    case Shape::Kind::Sphere:
      return 4.0 * kPi * s.half.x() * s.half.x();
  }
  return 0.0;
}

struct SurfacePoint {
  Vec3 position;
  Vec3 normal;
  Vec3 texture;  // coordinates the checker texture is evaluated at
};

SurfacePoint sample(const Shape& s, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SurfacePoint p;
  switch (s.kind) {
    case Shape::Kind::Box: {
      const Vec3& h = s.half;
      const double faces[3] = {h.y() * h.z(), h.x() * h.z(), h.x() * h.y()};
      const double pick = std::uniform_real_distribution<double>(0.0, faces[0] + faces[1] + faces[2])(rng);
      const int axis = pick < faces[0] ? 0 : (pick < faces[0] + faces[1] ? 1 : 2);
      const double side = u(rng) < 0 ? -1.0 : 1.0;
      Vec3 local(u(rng) * h.x(), u(rng) * h.y(), u(rng) * h.z());
      local[axis] = side * h[axis];
      p.position = s.center + local;
      p.normal = Vec3::Zero();
      p.normal[axis] = side;
      p.texture = local;
      break;
    }
    case Shape::Kind::Cylinder: {
      const double r = s.half.x(), hh = s.half.z();
      const double side = 2.0 * kPi * r * 2.0 * hh, cap = kPi * r * r;
      const double pick = std::uniform_real_distribution<double>(0.0, side + 2 * cap)(rng);
      const double phi = kPi * u(rng);
      if (pick < side) {
        const double z = u(rng) * hh;
        p.position = s.center + Vec3(r * std::cos(phi), r * std::sin(phi), z);
        p.normal = Vec3(std::cos(phi), std::sin(phi), 0);
        p.texture = Vec3(phi * r, z, 0);
      } else {
        const double rr = r * std::sqrt(0.5 * (u(rng) + 1.0));
        const double z = pick < side + cap ? hh : -hh;
        p.position = s.center + Vec3(rr * std::cos(phi), rr * std::sin(phi), z);
        p.normal = Vec3(0, 0, z > 0 ? 1 : -1);
        p.texture = Vec3(rr * std::cos(phi), rr * std::sin(phi), 0);
      }
      break;
    }
    case Shape::Kind::Sphere: {
      std::normal_distribution<double> n(0.0, 1.0);
      Vec3 d(n(rng), n(rng), n(rng));
      d.normalize();
      p.position = s.center + s.half.x() * d;
      p.normal = d;
      p.texture = Vec3(std::atan2(d.y(), d.x()) * s.half.x(), std::asin(std::clamp(d.z(), -1.0, 1.0)) * s.half.x(), 0);
      break;
    }
  }
  return p;
}

}  // namespace

Vec3f Builder::paletteColor(int index) {
  // Well-separated hues, saturation and value varied by the seed.
  const double shift = uniform(0.0, 0.08), sat = uniform(0.55, 0.8), val = uniform(0.75, 0.95);
  const std::array<float, 3> c = nodeColor(index, shift, sat, val);
  return Vec3f(c[0], c[1], c[2]);
}

SynthScene Builder::build(const std::string& name, std::vector<Part> parts, const SynthOptions& options,
                          double duration, double bendAmplitude) {
  SynthScene scene;
  scene.name = name;
  scene.duration = duration;
  const int n = static_cast<int>(parts.size());

  // Gaussians per shape by surface area; every shape gets at least one.
  std::vector<std::pair<int, const Shape*>> shapes;
  double totalArea = 0.0;
  for (int i = 0; i < n; ++i)
    for (const Shape& s : parts[i].shapes) {
      shapes.emplace_back(i, &s);
      totalArea += area(s);
    }
  std::vector<size_t> counts(shapes.size());
  size_t assigned = 0;
  for (size_t k = 0; k < shapes.size(); ++k) {
    counts[k] = std::max<size_t>(1, static_cast<size_t>(options.gaussians * area(*shapes[k].second) / totalArea));
    assigned += counts[k];
  }
  while (assigned > options.gaussians) {  // rounding up small shapes may overshoot
    auto big = std::max_element(counts.begin(), counts.end());
    --*big;
    --assigned;
  }
  counts[0] += options.gaussians - assigned;

  GaussianCloud& cloud = scene.cloud;
  cloud.resize(options.gaussians, options.shDegree);
  scene.bendWeight.assign(options.gaussians, 0.0f);
  std::normal_distribution<float> shNoise(0.0f, 0.04f);
  std::uniform_real_distribution<float> colorNoise(-0.06f, 0.06f);
  const double spacing = std::sqrt(totalArea / static_cast<double>(options.gaussians));
  const int rest = cloud.restPerGaussian();

  std::vector<Vec3> centroid(n, Vec3::Zero());
  std::vector<size_t> owned(n, 0);
  size_t g = 0;
  for (size_t k = 0; k < shapes.size(); ++k) {
    const int node = shapes[k].first;
    const Shape& s = *shapes[k].second;
    const Part& part = parts[node];
    for (size_t j = 0; j < counts[k]; ++j, ++g) {
      const SurfacePoint sp = sample(s, rng_);
      cloud.setPosition(g, sp.position.cast<float>());
      const Vec3 c = sp.texture * s.checker;
      const bool dark = (static_cast<long>(std::floor(c.x())) + static_cast<long>(std::floor(c.y())) +
                         static_cast<long>(std::floor(c.z()))) & 1;
      Vec3f rgb = s.color * (dark ? 0.55f : 1.0f);
      for (int a = 0; a < 3; ++a) rgb[a] = std::clamp(rgb[a] + colorNoise(rng_), 0.02f, 0.98f);
      cloud.setBaseColor(g, rgb);
      for (int r = 0; r < rest; ++r) cloud.fRest[g * rest + r] = shNoise(rng_);
      const float tangent = static_cast<float>(0.8 * spacing);
      cloud.setScale(g, Vec3f(tangent, tangent, 0.15f * tangent));
      cloud.setRotation(g, Quatf::FromTwoVectors(Vec3f::UnitZ(), sp.normal.cast<float>()));
      cloud.setOpacity(g, 0.9f);
      cloud.nodeIds[g] = node;
      centroid[node] += sp.position;
      ++owned[node];
      if (part.edge == EdgeType::NonRigid && part.bendLength > 0.0) {
        const double along = (sp.position - part.joint.center).dot(part.bendDirection) / part.bendLength;
        scene.bendWeight[g] = static_cast<float>(std::clamp(along, 0.0, 1.0) * std::clamp(along, 0.0, 1.0) *
                                                 bendAmplitude);
      }
    }
  }

  std::vector<MotionNode> nodes(n);
  std::vector<JointMotion> joints(n);
  std::vector<int> layer(n, 0);
  for (int i = 0; i < n; ++i) {
    const Part& p = parts[i];
    MotionNode& m = nodes[i];
    m.id = i;
    m.parent = p.parent;
    layer[i] = p.parent < 0 ? 0 : layer[p.parent] + 1;
    m.layer = layer[i];
    m.edge = p.edge;
    m.name = p.name;
    const Vec3f col = p.shapes.empty() ? Vec3f::Ones() : p.shapes.front().color;
    m.color = {col.x(), col.y(), col.z()};
    m.canonicalCenter = p.joint.center;
    m.gaussians = owned[i];
    m.anchor = owned[i] ? Vec3(centroid[i] / static_cast<double>(owned[i])) : p.joint.center;
    joints[i] = p.joint;
  }
  scene.tree = MotionTree(std::move(nodes));
  scene.motion = std::make_shared<AnalyticMotion>(std::move(joints));

  scene.boundsMin = Vec3::Constant(1e30);
  scene.boundsMax = Vec3::Constant(-1e30);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Vec3 x = cloud.position(i).cast<double>();
    scene.boundsMin = scene.boundsMin.cwiseMin(x);
    scene.boundsMax = scene.boundsMax.cwiseMax(x);
  }
  return scene;
}

}  // namespace mhg::synth::detail
