#include "satsim/fsw/slew_guidance.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace satsim::fsw;

TEST(SlewGuidance, ProfileIsRestToRestAndRespectsTheLimits) {
  const Quat q0 = Quat::Identity();
  const Quat q1(Eigen::AngleAxisd(30 * M_PI / 180, Vec3::UnitX()));
  const EigenAxisSlew s(q0, q1, 5.0, 10.0, {1.0, 1.0});
  EXPECT_FALSE(s.stretched());
  EXPECT_NEAR(s.angle(), 30 * M_PI / 180, 1e-12);
  EXPECT_LT(s.At(15.0).q_LR.angularDistance(q1), 1e-12);
  EXPECT_LT(s.At(5.0).q_LR.angularDistance(q0), 1e-12);
  EXPECT_NEAR(s.At(10.0).w_LR_R.x(), 2 * s.angle() / 10.0, 1e-12);   // peak rate mid-slew
  EXPECT_NEAR(s.At(15.0).w_LR_R.norm(), 0.0, 1e-15);
  // The rate integrates to the angle (trapezoid over 1 ms steps).
  double phi = 0;
  for (double t = 5.0; t < 15.0; t += 1e-3) phi += 0.5e-3 * (s.At(t).w_LR_R.x() + s.At(t + 1e-3).w_LR_R.x());
  EXPECT_NEAR(phi, s.angle(), 1e-8);
  // Too fast for the limits: stretched to the slowest of the two.
  const EigenAxisSlew slow(q0, q1, 0, 10.0, {0.02, 1.0});
  EXPECT_TRUE(slow.stretched());
  EXPECT_NEAR(slow.peak_rate(), 0.02, 1e-12);
}

// A rigid body (H = 0) driven by the tracking torque follows a 60 deg slew and ends within 0.01 arcmin.
TEST(SlewGuidance, TrackingLawFollowsTheSlew) {
  const Mat3 J = Eigen::Vector3d(52, 67, 64).asDiagonal();
  const Quat q1(Eigen::AngleAxisd(60 * M_PI / 180, Vec3(1, -2, 0.5).normalized()));
  const EigenAxisSlew s(Quat::Identity(), q1, 0, 20, {1, 1});
  Quat q = Quat::Identity();
  Vec3 w = Vec3::Zero();
  const double dt = 1e-3;
  double max_err = 0;
  for (double t = 0; t < 30; t += dt) {
    const TrackingState ts = TrackingTorque(J, q, w, Vec3::Zero(), Quat::Identity(), Vec3::Zero(), s.At(t), {1.5, 0.9});
    // J w' + w x J w = M (an ideal actuator: dH/dt = -M)
    const Vec3 wd = J.inverse() * (ts.M - w.cross(J * w));
    w += wd * dt;
    q = (q * Quat(Eigen::AngleAxisd(w.norm() * dt, w.norm() > 0 ? Vec3(w.normalized()) : Vec3::UnitX()))).normalized();
    max_err = std::max(max_err, ts.error.norm());
  }
  EXPECT_LT(q.angularDistance(q1) * 180 / M_PI * 60, 0.01);
  EXPECT_LT(max_err * 180 / M_PI, 0.5);   // tracks within half a degree throughout
}

TEST(SlewGuidance, OrbitalFrameL) {
  const Vec3 p(7e6, 0, 0), v(0, 7.5e3 * std::cos(0.3), 7.5e3 * std::sin(0.3));
  Vec3 w;
  const Quat q_NL = OrbitalFrameL(p, v, &w);
  EXPECT_LT((q_NL * Vec3::UnitZ() - p.normalized()).norm(), 1e-14);
  EXPECT_LT((q_NL * Vec3::UnitY() - p.cross(v).normalized()).norm(), 1e-14);
  EXPECT_NEAR(w.y(), 7.5e3 / 7e6, 1e-15);
}
