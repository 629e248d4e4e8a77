#include "satsim/fsw/field_monitor.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

using namespace satsim::fsw;

// A body spinning at w in a constant inertial field sees b_B(t) = R(-w t) b: the monitor's w_perp
// must recover the part of w normal to b.
TEST(FieldMonitor, RecoversTheRateNormalToTheField) {
  FieldMonitor m({0.0});
  const Eigen::Vector3d w(0.001, 0.002, -0.0015);   // rad/s
  const Eigen::Vector3d b_N(20e-6, 5e-6, -30e-6);
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.1 * k;
    const Eigen::Quaterniond q_NB(Eigen::AngleAxisd(w.norm() * t, w.normalized()));
    m.Update(t, q_NB.conjugate() * b_N);
  }
  const Eigen::Vector3d b = m.b_est_B().normalized();
  const Eigen::Vector3d w_perp_true = w - w.dot(b) * b;
  EXPECT_LT((m.w_perp_B() - w_perp_true).norm(), 1e-4 * w.norm());
  EXPECT_EQ(m.samples(), 11u);
}

TEST(FieldMonitor, LowPassSmoothsASteadyField) {
  FieldMonitor m({10.0});
  m.Update(0.0, Eigen::Vector3d(1, 0, 0));
  for (int k = 1; k <= 100; ++k) m.Update(k, Eigen::Vector3d(0, 0, 0));
  EXPECT_NEAR(m.b_est_B().x(), std::pow(10.0 / 11.0, 100), 1e-12);
}
