#include "mhg/train/rigid_parts.h"

#include <Eigen/Dense>
#include <algorithm>
#include <numeric>
#include <random>
#include <stdexcept>

#include "mhg/bundle/model_bundle.h"
#include "mhg/cluster/nearest.h"
#include "mhg/train/part_motion.h"
#include "mhg/math/so3.h"

namespace mhg::train {

namespace {

std::vector<double> sampleTimes(int k) {
  std::vector<double> t(k);
  for (int i = 0; i < k; ++i) t[i] = k > 1 ? static_cast<double>(i) / (k - 1) : 0.0;
  return t;
}

// The top principal components of the rows (centred), from a uniform subsample of them.
Eigen::MatrixXf principalAxes(const Eigen::MatrixXf& rows, const Eigen::RowVectorXf& mean, int components,
                              size_t sample, double* explained) {
  const Eigen::Index n = rows.rows(), d = rows.cols();
  std::vector<Eigen::Index> pick(static_cast<size_t>(n));
  std::iota(pick.begin(), pick.end(), Eigen::Index{0});
  std::mt19937 rng(7);
  std::shuffle(pick.begin(), pick.end(), rng);
  pick.resize(std::min<size_t>(pick.size(), sample));
  Eigen::MatrixXf s(static_cast<Eigen::Index>(pick.size()), d);
  for (size_t r = 0; r < pick.size(); ++r) s.row(static_cast<Eigen::Index>(r)) = rows.row(pick[r]) - mean;
  const Eigen::MatrixXd cov = (s.transpose() * s).cast<double>() / std::max<double>(1, s.rows() - 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  const int c = static_cast<int>(std::min<Eigen::Index>(components, d));
  const double total = std::max(1e-30, eig.eigenvalues().sum());
  *explained = eig.eigenvalues().tail(c).sum() / total;
  return eig.eigenvectors().rightCols(c).cast<float>();  // ascending order: the last are the largest
}

// The features with translations in scene units, and T from the same samples (each time is
// asked of the source once: for a trained model that is a network evaluation of every Gaussian).
std::vector<float> unscaledFeatures(const DeformationSource& source, int times, int neighbours,
                                    double* translationRange) {
  const GaussianCloud& c = source.canonical();
  const size_t n = c.size(), k = static_cast<size_t>(times);
  std::vector<float> f(n * 6 * k);
  std::vector<Quat> rest(n);
  for (size_t i = 0; i < n; ++i) {
    const float* r = &c.rotations[4 * i];
    rest[i] = Quat(r[0], r[1], r[2], r[3]).normalized();
  }
  const size_t m = neighbours > 1 ? std::min<size_t>(static_cast<size_t>(neighbours), n) : 0;
  const std::vector<uint32_t> near = m ? cluster::nearestNeighbours(c.positions.data(), n, 3, m) : std::vector<uint32_t>{};
  std::vector<Vec3> centre(m ? n : 0, Vec3::Zero());  // each neighbourhood's canonical centroid
  for (size_t i = 0; i < centre.size(); ++i) {
    for (size_t j = 0; j < m; ++j) centre[i] += c.position(near[i * m + j]).cast<double>();
    centre[i] /= static_cast<double>(m);
  }
  const std::vector<double> t = sampleTimes(times);
  for (size_t s = 0; s < k; ++s) {
    const DeformedState at = source.at(t[s]);
    *translationRange = std::max(*translationRange, largestDisplacement(c, at.positions));
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; ++i) {
      Rigid motion;
      if (m) {  // the neighbourhood's rigid motion: positions only
        Vec3 b = Vec3::Zero();
        for (size_t j = 0; j < m; ++j) b += at.positions[near[i * m + j]].cast<double>();
        b /= static_cast<double>(m);
        Mat3 H = Mat3::Zero();
        for (size_t j = 0; j < m; ++j) {
          const uint32_t q = near[i * m + j];
          H += (c.position(q).cast<double>() - centre[i]) * (at.positions[q].cast<double>() - b).transpose();
        }
        motion = kabsch(H, centre[i], b);
      } else {  // the Gaussian's own rotation
        motion.q = at.rotations[i].cast<double>() * rest[i].conjugate();
        motion.t = at.positions[i].cast<double>() - motion.q * c.position(i).cast<double>();
      }
      const Vec3 w = so3::log(motion.q);
      float* row = &f[(i * k + s) * 6];
      for (int a = 0; a < 3; ++a) row[a] = static_cast<float>(w[a]), row[3 + a] = static_cast<float>(motion.t[a]);
    }
  }
  return f;
}

// Translation channels (3-5 of every 6) divided by T.
void scaleTranslations(std::vector<float>& f, double T) {
  for (size_t r = 0; r < f.size(); r += 6)
    for (int a = 3; a < 6; ++a) f[r + a] = static_cast<float>(f[r + a] / T);
}

}  // namespace

std::vector<float> rigidMotionFeatures(const DeformationSource& source, int times, int neighbours,
                                       double translationRange) {
  double measured = 0;
  std::vector<float> f = unscaledFeatures(source, times, neighbours, &measured);
  scaleTranslations(f, translationRange);
  return f;
}

RigidParts findRigidParts(const DeformationSource& source, const RigidPartOptions& o) {
  if (o.times < 2) throw std::invalid_argument("rigid parts: at least two times are needed");
  if (o.components < 1) throw std::invalid_argument("rigid parts: at least one component is needed");
  RigidParts out;
  const GaussianCloud& c = source.canonical();
  const size_t n = c.size();
  std::vector<float> f = unscaledFeatures(source, o.times, o.neighbours, &out.translationRange);
  scaleTranslations(f, std::max(out.translationRange, 1e-9));
  const Eigen::Index d = 6 * o.times;
  const Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> rows(
      f.data(), static_cast<Eigen::Index>(n), d);
  const Eigen::RowVectorXf mean = rows.colwise().mean();
  const Eigen::MatrixXf axes = principalAxes(rows, mean, o.components, o.pcaSample, &out.explained);
  const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> projected =
      (rows.rowwise() - mean) * axes;
  const cluster::HdbscanResult r =
      cluster::hdbscan(projected.data(), n, static_cast<size_t>(projected.cols()), o.clustering);
  out.labels = r.labels;
  out.parts = r.clusters;
  return out;
}

}  // namespace mhg::train
