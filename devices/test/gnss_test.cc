#include "satsim/devices/gnss.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace satsim::devices;

namespace {
GnssTruth Truth() {
  GnssTruth t;
  t.p_EB_E = Eigen::Vector3d(7.0e6, -1.0e5, 2.0e5);
  t.v_EB_E = Eigen::Vector3d(10.0, 7400.0, -3.0);
  t.q_EB = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  return t;
}
}  // namespace

// Earth-fixed conversion: a point fixed on the rotating Earth has zero velocity in E.
TEST(Gnss, InertialToEarthFixed) {
  const double gmst = 1.234, we = 7.292115e-5;
  const Eigen::Quaterniond q_NE(Eigen::AngleAxisd(gmst, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d p_E(6.4e6, 1.0e6, 3.0e5);
  const Eigen::Vector3d p_N = q_NE * p_E;
  const Eigen::Vector3d v_N = Eigen::Vector3d(0, 0, we).cross(p_N);
  const Eigen::Quaterniond q_NB = q_NE;   // body aligned with E
  const GnssTruth t = GnssTruth::FromInertial(p_N, v_N, q_NB, gmst, we);
  EXPECT_LT((t.p_EB_E - p_E).norm(), 1e-6);
  EXPECT_LT(t.v_EB_E.norm(), 1e-9);
  EXPECT_LT(t.q_EB.angularDistance(Eigen::Quaterniond::Identity()), 1e-12);
}

// Mean and sigma of the position, velocity and attitude noise within 4 standard errors.
TEST(Gnss, NoiseStatisticsMatchTheConfiguration) {
  GnssConfig c;
  c.position_sigma = 5.0;
  c.velocity_sigma = 0.05;
  c.attitude_sigma = 1e-4;
  c.seed = 99;
  GnssReceiver r(c);
  const GnssTruth t = Truth();
  const int n = 20000;
  Eigen::Vector3d sp = Eigen::Vector3d::Zero(), sp2 = sp, sv = sp, sv2 = sp, sa = sp, sa2 = sp;
  for (int i = 0; i < n; ++i) {
    const GnssFix f = r.Measure(i, t);
    ASSERT_TRUE(f.valid);
    const Eigen::Vector3d dp = f.p_EB_E - t.p_EB_E, dv = f.v_EB_E - t.v_EB_E;
    const Eigen::AngleAxisd aa(t.q_EB.conjugate() * f.q_EB);
    const Eigen::Vector3d da = aa.angle() * aa.axis() * (aa.angle() > M_PI ? -1 : 1);
    sp += dp; sp2 += dp.cwiseProduct(dp); sv += dv; sv2 += dv.cwiseProduct(dv); sa += da; sa2 += da.cwiseProduct(da);
  }
  auto check = [&](const Eigen::Vector3d& s, const Eigen::Vector3d& s2, double sigma, const char* what) {
    for (int i = 0; i < 3; ++i) {
      const double mean = s[i] / n, sd = std::sqrt(s2[i] / n - mean * mean);
      EXPECT_NEAR(mean, 0.0, 4 * sigma / std::sqrt(n)) << what << i;
      EXPECT_NEAR(sd, sigma, 4 * sigma / std::sqrt(2.0 * n)) << what << i;
    }
  };
  check(sp, sp2, c.position_sigma, "position axis ");
  check(sv, sv2, c.velocity_sigma, "velocity axis ");
  check(sa, sa2, c.attitude_sigma, "attitude axis ");
}

TEST(Gnss, SameSeedSameStreamWhateverTheFailures) {
  GnssConfig c;
  c.position_sigma = 3;
  c.seed = 7;
  GnssReceiver a(c), b(c);
  for (int i = 0; i < 10; ++i) {
    if (i == 3) b.SetHealth(Health::kOff);
    if (i == 6) b.SetHealth(Health::kNominal);
    const GnssFix fa = a.Measure(i, Truth()), fb = b.Measure(i, Truth());
    if (i >= 3 && i < 6) {
      EXPECT_FALSE(fb.valid);
    } else {
      EXPECT_EQ(fa.p_EB_E, fb.p_EB_E) << i;
    }
  }
}

TEST(Gnss, OutagesAndFailureModes) {
  GnssConfig c;
  c.outages = {{10.0, 20.0}};
  c.failure_position_bias_E = Eigen::Vector3d(100, 0, 0);
  GnssReceiver r(c);
  EXPECT_TRUE(r.Measure(9.9, Truth()).valid);
  EXPECT_FALSE(r.Measure(10.0, Truth()).valid);
  EXPECT_FALSE(r.Measure(19.9, Truth()).valid);
  const GnssFix good = r.Measure(20.0, Truth());
  EXPECT_TRUE(good.valid);
  r.SetHealth(Health::kStuck);
  GnssTruth moved = Truth();
  moved.p_EB_E.x() += 1000;
  EXPECT_EQ(r.Measure(21, moved).p_EB_E, good.p_EB_E);
  r.SetHealth(Health::kBiased);
  EXPECT_NEAR((r.Measure(22, Truth()).p_EB_E - Truth().p_EB_E).x(), 100.0, 1e-9);
  r.SetHealth(Health::kFailed);
  EXPECT_FALSE(r.Measure(23, Truth()).valid);
  EXPECT_FALSE(r.SetHealth(Health::kNominal).accepted);
  EXPECT_FALSE(r.Measure(24, Truth()).valid);
}

#include "satsim/devices/attitude_sensor.h"

TEST(AttitudeSensor, NoiseStatisticsAndStuck) {
  AttitudeSensorConfig c;
  c.attitude_sigma = 2e-5;
  c.rate_sigma = 1e-5;
  c.rate_bias_B = Eigen::Vector3d(1e-4, 0, 0);
  c.seed = 11;
  AttitudeSensor s(c);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(1.0, Eigen::Vector3d(0, 1, 1).normalized()));
  const Eigen::Vector3d w(0.01, -0.02, 0.03);
  const int n = 20000;
  Eigen::Vector3d sw = Eigen::Vector3d::Zero(), sw2 = sw, sa2 = sw;
  for (int i = 0; i < n; ++i) {
    const AttitudeSample m = s.Measure(q, w);
    const Eigen::Vector3d dw = m.w_NB_B - w;
    sw += dw;
    sw2 += dw.cwiseProduct(dw);
    const Eigen::AngleAxisd aa(q.conjugate() * m.q_NB);
    const Eigen::Vector3d da = aa.angle() * aa.axis();
    sa2 += da.cwiseProduct(da);
  }
  for (int i = 0; i < 3; ++i) {
    const double mean = sw[i] / n;
    EXPECT_NEAR(mean, c.rate_bias_B[i], 4 * c.rate_sigma / std::sqrt(n));
    EXPECT_NEAR(std::sqrt(sw2[i] / n - mean * mean), c.rate_sigma, 4 * c.rate_sigma / std::sqrt(2.0 * n));
    EXPECT_NEAR(std::sqrt(sa2[i] / n), c.attitude_sigma, 4 * c.attitude_sigma / std::sqrt(2.0 * n));
  }
  const AttitudeSample last = s.Measure(q, w);
  s.SetHealth(Health::kStuck);
  EXPECT_EQ(s.Measure(q, -w).w_NB_B, last.w_NB_B);
}
