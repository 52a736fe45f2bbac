#include "mhg/train/part_motion.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "mhg/cluster/nearest.h"

namespace mhg::train {
namespace {

Rigid kabschFit(const std::vector<Vec3>& from, const std::vector<Vec3>& to) {
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();
  for (size_t i = 0; i < from.size(); ++i) a += from[i], b += to[i];
  a /= static_cast<double>(from.size());
  b /= static_cast<double>(from.size());
  Mat3 H = Mat3::Zero();
  for (size_t i = 0; i < from.size(); ++i) H += (from[i] - a) * (to[i] - b).transpose();
  return kabsch(H, a, b);
}

}  // namespace

Rigid kabsch(const Mat3& H, const Vec3& a, const Vec3& b) {
  const Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  const Mat3 R = svd.matrixV() * D * svd.matrixU().transpose();
  return {Quat(R).normalized(), b - R * a};
}

Rigid PartMotions::at(int part, double t) const {
  const std::vector<Rigid>& m = motion[static_cast<size_t>(part)];
  const double u = std::clamp(t, 0.0, 1.0) * static_cast<double>(m.size() - 1);
  const size_t k = std::min(static_cast<size_t>(u), m.size() - 2);
  const double f = u - static_cast<double>(k);
  return {m[k].q.slerp(f, m[k + 1].q), (1 - f) * m[k].t + f * m[k + 1].t};
}

PartMotions fitPartMotions(const DeformationSource& source, const std::vector<int>& labels, int parts, int times,
                           double translationRange) {
  const GaussianCloud& c = source.canonical();
  if (labels.size() != c.size()) throw std::invalid_argument("part motions: labels do not match the Gaussians");
  if (parts < 1 || times < 2) throw std::invalid_argument("part motions: needs a part and two times");
  const double T = std::max(translationRange, 1e-9);
  std::vector<std::vector<size_t>> members(static_cast<size_t>(parts));
  std::vector<size_t> noise;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] >= 0 && labels[i] < parts) members[static_cast<size_t>(labels[i])].push_back(i);
    else noise.push_back(i);
  }
  for (int p = 0; p < parts; ++p)
    if (members[static_cast<size_t>(p)].size() < 3)
      throw std::invalid_argument("part motions: part " + std::to_string(p) + " has fewer than 3 Gaussians");

  PartMotions out;
  out.translationRange = T;
  out.motion.assign(static_cast<size_t>(parts), {});
  std::vector<double> squared(static_cast<size_t>(parts), 0.0), moved(static_cast<size_t>(parts), 0.0);
  // noiseError[j * parts + p]: how far part p's motion carries noise Gaussian j from its path.
  std::vector<double> noiseError(noise.size() * static_cast<size_t>(parts), 0.0);
  std::vector<Vec3> from, to;
  for (int s = 0; s < times; ++s) {
    const double t = static_cast<double>(s) / (times - 1);
    out.times.push_back(t);
    const DeformedState at = source.at(t);
    for (int p = 0; p < parts; ++p) {
      from.clear();
      to.clear();
      for (size_t i : members[static_cast<size_t>(p)]) {
        from.push_back(c.position(i).cast<double>());
        to.push_back(at.positions[i].cast<double>());
      }
      const Rigid m = kabschFit(from, to);
      out.motion[static_cast<size_t>(p)].push_back(m);
      for (size_t k = 0; k < from.size(); ++k) {
        squared[static_cast<size_t>(p)] += (m.apply(from[k]) - to[k]).squaredNorm();
        moved[static_cast<size_t>(p)] += (to[k] - from[k]).squaredNorm();
      }
      for (size_t j = 0; j < noise.size(); ++j)
        noiseError[j * static_cast<size_t>(parts) + static_cast<size_t>(p)] +=
            (m.apply(c.position(noise[j]).cast<double>()) - at.positions[noise[j]].cast<double>()).squaredNorm();
    }
  }
  out.labels = labels;
  for (size_t j = 0; j < noise.size(); ++j) {
    const double* e = &noiseError[j * static_cast<size_t>(parts)];
    out.labels[noise[j]] = static_cast<int>(std::min_element(e, e + parts) - e);
  }
  out.sizes.assign(static_cast<size_t>(parts), 0);
  out.centroids.assign(static_cast<size_t>(parts), Vec3::Zero());
  for (size_t i = 0; i < c.size(); ++i) {
    ++out.sizes[static_cast<size_t>(out.labels[i])];
    out.centroids[static_cast<size_t>(out.labels[i])] += c.position(i).cast<double>();
  }
  for (int p = 0; p < parts; ++p) out.centroids[static_cast<size_t>(p)] /= static_cast<double>(out.sizes[static_cast<size_t>(p)]);
  // Contact between parts: each part's Gaussians against a k-d tree of each other part's.
  Vec3 lo, hi;
  c.bounds(&lo, &hi);
  const double S = std::max((hi - lo).norm(), 1e-9);
  std::vector<std::vector<float>> points(static_cast<size_t>(parts));
  for (size_t i = 0; i < c.size(); ++i) {
    const Vec3f x = c.position(i);
    points[static_cast<size_t>(out.labels[i])].insert(points[static_cast<size_t>(out.labels[i])].end(), {x.x(), x.y(), x.z()});
  }
  out.contact.assign(static_cast<size_t>(parts), std::vector<double>(static_cast<size_t>(parts), 0.0));
  for (int a = 0; a < parts; ++a)
    for (int b = a + 1; b < parts; ++b) {
      const std::vector<float>& pa = points[static_cast<size_t>(a)];
      const std::vector<float>& pb = points[static_cast<size_t>(b)];
      const std::vector<uint32_t> near = cluster::nearestPoints(pa.data(), pa.size() / 3, pb.data(), pb.size() / 3, 3);
      double least = std::numeric_limits<double>::infinity();
      for (size_t k = 0; k < near.size(); ++k) {
        const float* x = &pb[3 * k];
        const float* y = &pa[3 * static_cast<size_t>(near[k])];
        least = std::min(least, std::sqrt(static_cast<double>((x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) +
                                                              (x[2] - y[2]) * (x[2] - y[2]))));
      }
      out.contact[static_cast<size_t>(a)][static_cast<size_t>(b)] = out.contact[static_cast<size_t>(b)][static_cast<size_t>(a)] =
          least / S;
    }
  // Relative motion on up to kRelativeSample of each part's Gaussians, evenly spaced.
  constexpr size_t kRelativeSample = 256;
  out.relative.assign(static_cast<size_t>(parts), std::vector<double>(static_cast<size_t>(parts), 0.0));
  for (int b = 0; b < parts; ++b) {
    const std::vector<size_t>& mb = members[static_cast<size_t>(b)];
    const size_t step = std::max<size_t>(1, mb.size() / kRelativeSample);
    for (int a = 0; a < parts; ++a) {
      if (a == b) continue;
      double sum = 0;
      size_t n = 0;
      for (size_t k = 0; k < mb.size(); k += step, ++n) {
        const Vec3 x = c.position(mb[k]).cast<double>();
        for (int s = 0; s < times; ++s)
          sum += (out.motion[static_cast<size_t>(a)][static_cast<size_t>(s)].apply(x) -
                  out.motion[static_cast<size_t>(b)][static_cast<size_t>(s)].apply(x))
                     .squaredNorm();
      }
      out.relative[static_cast<size_t>(a)][static_cast<size_t>(b)] = std::sqrt(sum / static_cast<double>(n * times)) / T;
    }
  }
  for (int p = 0; p < parts; ++p) {
    const double n = static_cast<double>(members[static_cast<size_t>(p)].size()) * times;
    out.residual.push_back(std::sqrt(squared[static_cast<size_t>(p)] / n) / T);
    out.movement.push_back(std::sqrt(moved[static_cast<size_t>(p)] / n) / T);
  }
  return out;
}

}  // namespace mhg::train
