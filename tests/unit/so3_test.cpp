#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mhg/math/rigid.h"
#include "mhg/math/se3.h"
#include "mhg/math/so3.h"

using namespace mhg;

namespace {
constexpr double kPi = 3.141592653589793;

Vec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Vec3(n(rng), n(rng), n(rng)).normalized();
}
}  // namespace

TEST(So3, ExpOfZeroIsIdentity) {
  const Quat q = so3::exp(Vec3::Zero());
  EXPECT_DOUBLE_EQ(q.w(), 1.0);
  EXPECT_DOUBLE_EQ(q.vec().norm(), 0.0);
  EXPECT_DOUBLE_EQ(so3::log(Quat::Identity()).norm(), 0.0);
}

TEST(So3, RoundTripAcrossAngles) {
  std::mt19937 rng(7);
  for (double angle : {1e-12, 1e-9, 1e-6, 1e-4, 1e-2, 0.5, 1.0, 2.0, 3.0, kPi - 1e-3, kPi - 1e-6, kPi - 1e-9}) {
    for (int k = 0; k < 20; ++k) {
      const Vec3 w = angle * randomUnit(rng);
      const Vec3 back = so3::log(so3::exp(w));
      EXPECT_LT((back - w).norm(), 1e-12 + 1e-9 * angle) << "angle " << angle;
    }
  }
}

TEST(So3, SmallAnglesKeepRelativePrecision) {
  const Vec3 w(3e-10, -1e-10, 2e-10);
  const Vec3 back = so3::log(so3::exp(w));
  EXPECT_NEAR((back - w).norm() / w.norm(), 0.0, 1e-9);
}

TEST(So3, MatchesEigenAngleAxis) {
  std::mt19937 rng(3);
  for (int k = 0; k < 100; ++k) {
    const Vec3 axis = randomUnit(rng);
    const double angle = std::uniform_real_distribution<double>(0.0, kPi)(rng);
    const Quat ref(Eigen::AngleAxisd(angle, axis));
    EXPECT_LT(so3::angleBetween(so3::exp(angle * axis), ref), 1e-12);
  }
}

TEST(So3, LogNearPiFromMatrix) {
  // A rotation by pi - eps: the log of the matrix must recover the angle and axis.
  const Vec3 axis = Vec3(1, 2, -0.5).normalized();
  for (double eps : {1e-3, 1e-6, 1e-8}) {
    const Mat3 R = Eigen::AngleAxisd(kPi - eps, axis).toRotationMatrix();
    const Vec3 w = so3::log(R);
    EXPECT_NEAR(w.norm(), kPi - eps, 1e-7);
    EXPECT_NEAR(std::abs(w.normalized().dot(axis)), 1.0, 1e-7);
  }
  // Exactly pi: either axis sign is the same rotation.
  const Vec3 w = so3::log(Quat(0.0, axis.x(), axis.y(), axis.z()));
  EXPECT_NEAR(w.norm(), kPi, 1e-12);
}

TEST(So3, LogIsSignInvariant) {
  const Quat q = so3::exp(Vec3(0.3, -0.2, 0.9));
  const Quat neg(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_LT((so3::log(q) - so3::log(neg)).norm(), 1e-14);
}

TEST(So3, PowerScalesTheAngle) {
  const Vec3 w(0.4, 0.1, -0.7);
  EXPECT_LT((so3::log(so3::power(so3::exp(w), 0.5)) - 0.5 * w).norm(), 1e-12);
  EXPECT_LT(so3::power(so3::exp(w), 0.0).vec().norm(), 1e-15);
  EXPECT_LT((so3::log(so3::power(so3::exp(w), -1.0)) + w).norm(), 1e-12);
}

TEST(Rigid, ComposeAndInverse) {
  const Rigid a{so3::exp(Vec3(0.1, 0.2, 0.3)), Vec3(1, 2, 3)};
  const Rigid b{so3::exp(Vec3(-0.5, 0.4, 0.0)), Vec3(-1, 0, 2)};
  const Vec3 x(0.3, -0.7, 1.1);
  EXPECT_LT((a.compose(b).apply(x) - a.apply(b.apply(x))).norm(), 1e-14);
  EXPECT_LT((a.inverse().apply(a.apply(x)) - x).norm(), 1e-14);
}

TEST(Se3, RoundTripAcrossAngles) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n;
  for (double angle : {0.0, 1e-10, 1e-6, 1e-3, 0.7, 2.0, kPi - 1e-4, kPi - 1e-8}) {
    for (int k = 0; k < 20; ++k) {
      se3::Vec6 xi;
      xi << angle * randomUnit(rng), Vec3(n(rng), n(rng), n(rng));
      const se3::Vec6 back = se3::log(se3::exp(xi));
      EXPECT_LT((back - xi).norm(), 1e-7) << "angle " << angle;
    }
  }
}

TEST(Se3, ExpIsTheScrewMotion) {
  // A pure translation, and a rotation about an axis through a point p: exp(w, -w x p).
  se3::Vec6 xi;
  xi << 0, 0, 0, 1, 2, 3;
  EXPECT_LT((se3::exp(xi).t - Vec3(1, 2, 3)).norm(), 1e-15);
  const Vec3 w(0, 0, kPi / 2), p(1, 0, 0);
  xi << w, -w.cross(p);
  const Rigid g = se3::exp(xi);
  EXPECT_LT((g.apply(p) - p).norm(), 1e-12);                // the axis stays put
  EXPECT_LT((g.apply(Vec3(2, 0, 0)) - Vec3(1, 1, 0)).norm(), 1e-12);
  // Composing exp(xi/2) twice gives exp(xi).
  const Rigid half = se3::exp(0.5 * xi);
  EXPECT_LT((half.compose(half).apply(Vec3(0.3, 0.4, 0.5)) - g.apply(Vec3(0.3, 0.4, 0.5))).norm(), 1e-12);
}
