// Magnetorquers, CMGs, solar-array drive and thruster: saturation, limits, lag, rejection, failures.
#include <gtest/gtest.h>

#include <cmath>

#include "satsim/devices/cmg.h"
#include "satsim/devices/magnetorquer.h"
#include "satsim/devices/solar_array_drive.h"
#include "satsim/devices/thruster.h"

using namespace satsim::devices;

TEST(Magnetorquers, SaturatesPerAxisAndHolds) {
  MagnetorquerConfig c;
  c.m_max = 50;
  Magnetorquers m(c);
  ASSERT_TRUE(m.Command(0, Eigen::Vector3d(80, -20, -300), 16).accepted);
  EXPECT_EQ(m.Output(0, 1), Eigen::Vector3d(50, -20, -50));
  EXPECT_EQ(m.Output(15, 1), Eigen::Vector3d(50, -20, -50));
  EXPECT_EQ(m.Output(16, 1), Eigen::Vector3d::Zero());   // the hold is over
}

TEST(Magnetorquers, PowerAndEnergy) {
  MagnetorquerConfig c;
  c.m_max = 50;
  c.power_at_max = 4;
  Magnetorquers m(c);
  m.Command(0, Eigen::Vector3d(50, 25, 0), 0);
  for (int i = 0; i < 10; ++i) m.Output(i, 1);
  EXPECT_NEAR(m.power(), 4 * (1 + 0.25), 1e-12);
  EXPECT_NEAR(m.energy(), 10 * 5.0, 1e-9);
  EXPECT_NEAR(m.dipole_impulse(), 10 * std::sqrt(50.0 * 50 + 25 * 25), 1e-9);
}

// The mean over an interval of a first-order lag equals the analytic integral.
TEST(Magnetorquers, CurrentLagFollowsTheFirstOrderResponse) {
  MagnetorquerConfig c;
  c.time_constant = 2.0;
  Magnetorquers m(c);
  m.Command(0, Eigen::Vector3d(10, 0, 0), 0);
  double integral = 0;
  for (int i = 0; i < 4; ++i) integral += m.Output(i * 0.5, 0.5).x() * 0.5;
  const double exact = 10 * (2.0 - 2.0 * (1 - std::exp(-2.0 / 2.0)));   // int_0^2 10 (1 - e^{-t/2}) dt
  EXPECT_NEAR(integral, exact, 1e-12);
}

TEST(Magnetorquers, RejectsMalformedCommandsAndKeepsTheLastValid) {
  Magnetorquers m(MagnetorquerConfig{});
  m.Command(0, Eigen::Vector3d(1, 2, 3), 0);
  const CommandResult r = m.Command(1, Eigen::Vector3d(NAN, 0, 0), 0);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("m_cmd_B"), std::string::npos);
  EXPECT_FALSE(m.Command(1, Eigen::Vector3d(1, 1, 1), -1).accepted);
  EXPECT_EQ(m.Output(1, 1), Eigen::Vector3d(1, 2, 3));
}

TEST(Magnetorquers, FailureModes) {
  MagnetorquerConfig c;
  c.failure_bias_B = Eigen::Vector3d(0, 0, 5);
  Magnetorquers m(c);
  m.Command(0, Eigen::Vector3d(10, 0, 0), 0);
  m.Output(0, 1);
  m.SetHealth(Health::kStuck);
  m.Command(1, Eigen::Vector3d(-10, 0, 0), 0);
  EXPECT_EQ(m.Output(1, 1), Eigen::Vector3d(10, 0, 0));
  m.SetHealth(Health::kBiased);
  EXPECT_EQ(m.Output(2, 1), Eigen::Vector3d(-10, 0, 5));
  m.SetHealth(Health::kOff);
  EXPECT_EQ(m.Output(3, 1), Eigen::Vector3d::Zero());
  EXPECT_FALSE(m.Command(4, Eigen::Vector3d(1, 0, 0), 0).accepted);
}

TEST(Cmg, RateAndAccelerationLimits) {
  CmgConfig c;
  c.count = 4;
  c.max_rate = 1.0;
  c.max_accel = 2.0;
  CmgCluster g(c);
  ASSERT_TRUE(g.Command({1.0, -0.5, 0.0, 0.2}).accepted);
  auto r = g.Output(0.1);
  EXPECT_NEAR(r[0], 0.2, 1e-12);   // acceleration-limited ramp
  EXPECT_NEAR(r[1], -0.2, 1e-12);
  EXPECT_NEAR(r[3], 0.2, 1e-12);
  for (int i = 0; i < 10; ++i) r = g.Output(0.1);
  EXPECT_NEAR(r[0], 1.0, 1e-12);
  EXPECT_NEAR(r[1], -0.5, 1e-12);
  const CommandResult too_fast = g.Command({1.5, 0, 0, 0});
  EXPECT_FALSE(too_fast.accepted);
  EXPECT_NE(too_fast.reason.find("exceeds the limit"), std::string::npos);
  EXPECT_FALSE(g.Command({0, 0, 0}).accepted);
  EXPECT_FALSE(g.Command({0, NAN, 0, 0}).accepted);
  EXPECT_NEAR(g.command()[0], 1.0, 0);   // the last valid command stays
}

TEST(Cmg, AngleSensorQuantization) {
  CmgConfig c;
  c.angle_quantization = 0.01;
  CmgCluster g(c);
  const auto a = g.MeasureAngles({0.123, -0.456, 0.0049, 1.0});
  EXPECT_NEAR(a[0], 0.12, 1e-12);
  EXPECT_NEAR(a[1], -0.46, 1e-12);
  EXPECT_NEAR(a[2], 0.0, 1e-12);
}

TEST(Cmg, StuckFreezesTheRates) {
  CmgCluster g(CmgConfig{});
  g.Command({0.1, 0.1, 0.1, 0.1});
  g.Output(1.0);
  g.SetHealth(Health::kStuck);
  g.Command({0, 0, 0, 0});
  EXPECT_NEAR(g.Output(1.0)[2], 0.1, 1e-15);
}

TEST(SolarArrayDrive, StepsAtItsRateAndParks) {
  SadConfig c;
  c.step_angle = 0.1 * M_PI / 180;
  c.step_rate = 10;
  c.initial_angle = 2.0 * M_PI / 180;   // 20 steps out
  SolarArrayDrive d(c);
  EXPECT_EQ(d.step_count(), 20);
  ASSERT_TRUE(d.Command(SadMode::kPark, 0).accepted);
  EXPECT_NEAR(d.Output(1.0), -10 * c.step_angle, 1e-15);
  EXPECT_TRUE(d.moving());
  EXPECT_NEAR(d.Output(1.5), -10 * c.step_angle / 1.5, 1e-15);   // 15 possible, 10 left
  EXPECT_EQ(d.step_count(), 0);
  EXPECT_FALSE(d.moving());
  EXPECT_EQ(d.Output(1.0), 0.0);
  ASSERT_TRUE(d.Command(SadMode::kGoto, 0.3 * M_PI / 180 + 1e-6).accepted);   // rounds to 3 steps
  EXPECT_NEAR(d.Output(0.35), 3 * c.step_angle / 0.35, 1e-12);
  EXPECT_EQ(d.step_count(), 3);
}

TEST(SolarArrayDrive, RejectsOutOfRangeAndStuckHolds) {
  SolarArrayDrive d(SadConfig{});
  const CommandResult r = d.Command(SadMode::kGoto, 4.0);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("outside"), std::string::npos);
  EXPECT_FALSE(d.Command(SadMode::kGoto, NAN).accepted);
  EXPECT_EQ(d.target_steps(), 0);
  d.Command(SadMode::kGoto, 1.0);
  d.SetHealth(Health::kStuck);
  EXPECT_EQ(d.Output(1.0), 0.0);
  EXPECT_EQ(d.step_count(), 0);
}

TEST(Thruster, FiresBurnsAndRunsDry) {
  ThrusterConfig c;
  c.thrust = 1.0;
  c.isp = 1000;
  c.propellant_mass = 1.0 / (1000 * kStandardGravity) * 25.0;   // 25 s of firing
  c.min_on_time = 5;
  Thruster t(c);
  ASSERT_TRUE(t.Command(0, true).accepted);
  EXPECT_NEAR(t.Output(0, 10).thrust, 1.0, 1e-12);
  EXPECT_NEAR(t.NextChange(10), 25.0, 1e-9);
  EXPECT_NEAR(t.Output(10, 10).mass_flow, c.thrust / (c.isp * kStandardGravity), 1e-15);
  const ThrusterOutput last = t.Output(20, 10);   // 5 s of propellant left in a 10 s interval
  EXPECT_NEAR(last.thrust, 0.5, 1e-9);
  EXPECT_FALSE(t.valve_open());
  EXPECT_NEAR(t.on_time(), 25.0, 1e-9);
  EXPECT_NEAR(t.impulse(), 25.0, 1e-9);
  const CommandResult r = t.Command(30, true);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("propellant empty"), std::string::npos);
}

TEST(Thruster, MinimumOnTimeDefersAnEarlyClose) {
  ThrusterConfig c;
  c.min_on_time = 3;
  Thruster t(c);
  t.Command(0, true);
  t.Output(0, 1);
  t.Command(1, false);            // too early: deferred
  EXPECT_TRUE(t.valve_open());
  EXPECT_NEAR(t.NextChange(1), 3.0, 1e-12);
  EXPECT_GT(t.Output(1, 1).thrust, 0);
  EXPECT_GT(t.Output(2, 1).thrust, 0);
  EXPECT_EQ(t.Output(3, 1).thrust, 0);
  EXPECT_FALSE(t.valve_open());
  EXPECT_NEAR(t.on_time(), 3.0, 1e-12);
}

// A fire command with a duration closes the valve by itself then (the device asks to run at that time).
TEST(Thruster, TimedFiringClosesByItselfAtItsEnd) {
  ThrusterConfig c;
  c.thrust = 2.0;
  c.isp = 200;
  c.min_on_time = 1.0;
  c.propellant_mass = 10.0;
  Thruster t(c);
  ASSERT_TRUE(t.Command(100, true, 30).accepted);
  EXPECT_DOUBLE_EQ(t.NextChange(100), 130);
  EXPECT_DOUBLE_EQ(t.thrust_now(), 2.0);
  EXPECT_DOUBLE_EQ(t.mass_flow_now(), 2.0 / (200 * kStandardGravity));
  t.Output(100, 30);   // the whole interval open
  t.Settle(130);
  EXPECT_FALSE(t.valve_open());
  EXPECT_DOUBLE_EQ(t.on_time(), 30);
  EXPECT_DOUBLE_EQ(t.impulse(), 60);
  EXPECT_DOUBLE_EQ(t.thrust_now(), 0.0);
  // A duration shorter than the minimum on-time is stretched to it; a negative one is refused.
  ASSERT_TRUE(t.Command(200, true, 0.2).accepted);
  EXPECT_DOUBLE_EQ(t.NextChange(200), 201);
  EXPECT_FALSE(t.Command(300, true, -1).accepted);
}
