#include "mhg/train/rigid_parts.h"

#include <Eigen/Dense>
#include <algorithm>
#include <numeric>
#include <random>
#include <stdexcept>

#include "mhg/bundle/model_bundle.h"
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
std::vector<float> unscaledFeatures(const DeformationSource& source, int times, double* translationRange) {
  const GaussianCloud& c = source.canonical();
  const size_t n = c.size(), k = static_cast<size_t>(times);
  std::vector<float> f(n * 6 * k);
  std::vector<Quat> rest(n);
  for (size_t i = 0; i < n; ++i) {
    const float* r = &c.rotations[4 * i];
    rest[i] = Quat(r[0], r[1], r[2], r[3]).normalized();
  }
  const std::vector<double> t = sampleTimes(times);
  for (size_t s = 0; s < k; ++s) {
    const DeformedState at = source.at(t[s]);
    *translationRange = std::max(*translationRange, largestDisplacement(c, at.positions));
    for (size_t i = 0; i < n; ++i) {
      const Quat R = at.rotations[i].cast<double>() * rest[i].conjugate();
      const Vec3 w = so3::log(R);
      const Vec3 u = at.positions[i].cast<double>() - R * c.position(i).cast<double>();
      float* row = &f[(i * k + s) * 6];
      for (int a = 0; a < 3; ++a) row[a] = static_cast<float>(w[a]), row[3 + a] = static_cast<float>(u[a]);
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

std::vector<float> rigidMotionFeatures(const DeformationSource& source, int times, double translationRange) {
  double measured = 0;
  std::vector<float> f = unscaledFeatures(source, times, &measured);
  scaleTranslations(f, translationRange);
  return f;
}

RigidParts findRigidParts(const DeformationSource& source, const RigidPartOptions& o) {
  if (o.times < 2) throw std::invalid_argument("rigid parts: at least two times are needed");
  if (o.components < 1) throw std::invalid_argument("rigid parts: at least one component is needed");
  RigidParts out;
  const GaussianCloud& c = source.canonical();
  const size_t n = c.size();
  std::vector<float> f = unscaledFeatures(source, o.times, &out.translationRange);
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
