#include "satsim/fsw/attitude_math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace satsim::fsw;

namespace {
Quat RandomQuat(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  Quat q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized();
}
}  // namespace

// Shepperd's method equals the rotation everywhere, including rotations of 180 deg (trace = -1),
// where the printed formula (4) divides 0 by 0.
TEST(AttitudeMath, ShepperdRecoversEveryRotation) {
  std::mt19937_64 rng(3);
  for (int i = 0; i < 2000; ++i) {
    const Quat q = RandomQuat(rng);
    const Quat r = QuatFromMatrixShepperd(q.toRotationMatrix());
    EXPECT_LT(r.angularDistance(q), 1e-12) << i;
    EXPECT_GE(r.w(), 0.0);
  }
  const std::vector<Eigen::Vector3d> axes = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                             Eigen::Vector3d::UnitZ(), Eigen::Vector3d(1, 1, 1).normalized()};
  for (const Eigen::Vector3d& axis : axes) {
    const Quat q(Eigen::AngleAxisd(M_PI, axis));
    EXPECT_LT(QuatFromMatrixShepperd(q.toRotationMatrix()).angularDistance(q), 1e-12);
  }
}

TEST(AttitudeMath, SunTargetFrameIsEquation3) {
  const Eigen::Vector3d s = Eigen::Vector3d(0.9, 0.3, 0.1).normalized();
  const Eigen::Vector3d n = Eigen::Vector3d(-0.1, 0.2, 1.0).normalized();
  const Quat q_NS = SunTargetAttitude(s, n);
  EXPECT_LT((q_NS * Eigen::Vector3d::UnitY() - s).norm(), 1e-14);
  EXPECT_LT((q_NS * Eigen::Vector3d::UnitZ() - s.cross(n).normalized()).norm(), 1e-14);
  EXPECT_THROW(SunTargetAttitude(n, n), std::domain_error);
}

TEST(AttitudeMath, ErrorVectorIsMinusTheRotationVectorForSmallErrors) {
  const Quat q_NS = SunTargetAttitude(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 1));
  const Eigen::Vector3d phi(0.01, -0.02, 0.005);
  const Quat q_NB = q_NS * Quat(Eigen::AngleAxisd(phi.norm(), phi.normalized()));
  const AttitudeError e = ComputeAttitudeError(q_NS, q_NB);
  EXPECT_NEAR(e.angle, phi.norm(), 1e-12);
  // rho = 4 tan(angle/4) axis: equals phi to third order
  EXPECT_LT((e.epsilon + phi).norm(), 1e-6);
  EXPECT_LT((e.epsilon.normalized() + phi.normalized()).norm(), 1e-12);
  // The other sign of the same rotation gives the same error (e0 >= 0).
  Quat neg = q_NB;
  neg.coeffs() = -neg.coeffs();
  EXPECT_LT((ComputeAttitudeError(q_NS, neg).epsilon - e.epsilon).norm(), 1e-15);
  // 180 deg: |rho| = 4 tan(pi/4) = 4
  const Quat flip = q_NS * Quat(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(ComputeAttitudeError(q_NS, flip).epsilon.norm(), 4.0, 1e-12);
}

TEST(AttitudeMath, RateFromQuaternionsIsExactForAConstantRate) {
  const Eigen::Vector3d w(0.02, -0.01, 0.03);
  const Quat q0 = Quat(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  const double dt = 16;
  const Quat q1 = q0 * Quat(Eigen::AngleAxisd(w.norm() * dt, w.normalized()));
  EXPECT_LT((RateFromQuaternions(q0, q1, dt) - w).norm(), 1e-15);
}
