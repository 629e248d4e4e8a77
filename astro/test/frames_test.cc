// The quaternion convention of docs/frames.md, checked against independent constructions.
#include "satsim/astro/frames.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace satsim::astro;

// q_AB for B turned by +90 deg about A's z: B's x axis is A's y axis, so v_B = x maps to v_A = y.
TEST(Frames, QuaternionRotatesVectorsFromBIntoA) {
  const Quat q_AB(std::cos(M_PI / 4), 0, 0, std::sin(M_PI / 4));   // scalar first
  EXPECT_LT((q_AB * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
  double arr[4];
  QuatToArray(q_AB, arr);
  EXPECT_DOUBLE_EQ(arr[0], std::cos(M_PI / 4));   // scalar first in arrays and messages
  EXPECT_DOUBLE_EQ(arr[3], std::sin(M_PI / 4));
  EXPECT_TRUE(QuatFromArray(arr).isApprox(q_AB));
}

TEST(Frames, CompositionByMatchingLabels) {
  const Quat q_AB(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  const Quat q_BC(Eigen::AngleAxisd(-1.1, Vec3(-2, 0.5, 1).normalized()));
  const Vec3 v_C(0.3, -0.7, 2.0);
  EXPECT_LT(((q_AB * q_BC) * v_C - q_AB * (q_BC * v_C)).norm(), 1e-14);
  EXPECT_LT((q_AB.conjugate() * (q_AB * v_C) - v_C).norm(), 1e-14);
}

// dq_AB/dt = 1/2 q_AB (0, w_AB_B): integrating a constant body rate reproduces the rotation
// q_AB(t) = q_AB(0) * exp(w t / 2) (a rotation about the body-fixed axis).
TEST(Frames, KinematicsMatchesTheClosedFormForAConstantBodyRate) {
  const Vec3 w_B(0.02, -0.01, 0.03);
  const Quat q0(Eigen::AngleAxisd(0.7, Vec3(0, 1, 1).normalized()));
  Eigen::Vector4d q(q0.w(), q0.x(), q0.y(), q0.z());
  const double dt = 1e-3, t_end = 10.0;
  for (double t = 0; t < t_end - 1e-12; t += dt) {   // RK4
    auto f = [&](const Eigen::Vector4d& x) { return QuatDerivative(Quat(x[0], x[1], x[2], x[3]), w_B); };
    const Eigen::Vector4d k1 = f(q), k2 = f(q + 0.5 * dt * k1), k3 = f(q + 0.5 * dt * k2), k4 = f(q + dt * k3);
    q += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  const Quat expected = q0 * Quat(Eigen::AngleAxisd(w_B.norm() * t_end, w_B.normalized()));
  EXPECT_LT((Quat(q[0], q[1], q[2], q[3]).coeffs() - expected.coeffs()).norm(), 1e-10);
}

TEST(Frames, EarthFixedFrameTurnsBySiderealAngle) {
  const Quat q_NE = EarthFixedAttitude(M_PI / 2);
  EXPECT_LT((q_NE * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);   // E's x (Greenwich) at N's y
}
