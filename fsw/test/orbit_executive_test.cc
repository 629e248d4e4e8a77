// The on-board side of paper 002's corrections: burn attitudes, thruster choice, and a burn executed from
// time-tagged telecommands.
#include <gtest/gtest.h>

#include "satsim/fsw/orbit_executive.h"

namespace satsim::fsw {
namespace {

using Eigen::Vector3d;

TcFrame Frame(uint32_t seq, TcCommand c, int64_t exec_ns, std::vector<double> args) {
  TcFrame f;
  f.sequence_number = seq;
  f.command = static_cast<int32_t>(c);
  f.exec_time_ns = exec_ns;
  f.args = std::move(args);
  f.crc32 = TelecommandCrc32(f);
  return f;
}

constexpr int64_t kS = 1000000000;

// An eccentric orbit point away from the apsides: r and v not perpendicular.
const Vector3d kP(-7.0e6, 2.0e6, 5.5e6), kV(-1500.0, -6200.0, 2500.0);

TEST(BurnAttitude, XAtTheEarthAndTheCodedAxisAlongTheTransversal) {
  const Vector3d r = kP.normalized(), n = kP.cross(kV).normalized(), t = n.cross(r);
  // axis code -> (the body axis along +t, the expected third axis)
  struct Case { int axis; int along; double along_sign; int third; Vector3d third_N; };
  const Case cases[] = {{1, 1, +1, 2, -n}, {2, 1, -1, 2, n}, {3, 2, +1, 1, n}, {4, 2, -1, 1, -n}};
  for (const Case& c : cases) {
    const Eigen::Matrix3d R = BurnAttitudeNB(c.axis, kP, kV).toRotationMatrix();
    EXPECT_NEAR((R.col(0) + r).norm(), 0, 1e-12) << "axis " << c.axis;
    EXPECT_NEAR((R.col(c.along) - c.along_sign * t).norm(), 0, 1e-12) << "axis " << c.axis;
    EXPECT_NEAR((R.col(c.third) - c.third_N).norm(), 0, 1e-12) << "axis " << c.axis;
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  }
}

TEST(BurnAttitude, TheChosenThrusterPushesAlongSignTimesTheTransversal) {
  const Vector3d t = kP.cross(kV).normalized().cross(kP.normalized());
  const Vector3d thruster_B[] = {Vector3d::UnitY(), -Vector3d::UnitY(), Vector3d::UnitZ(), -Vector3d::UnitZ()};
  for (int axis = 1; axis <= 4; ++axis) {
    for (int sign : {+1, -1}) {
      const Vector3d thrust_dir_N = BurnAttitudeNB(axis, kP, kV) * thruster_B[BurnThruster(axis, sign)];
      EXPECT_NEAR((thrust_dir_N - sign * t).norm(), 0, 1e-12) << "axis " << axis << " sign " << sign;
    }
  }
}

TEST(OrbitExecutive, ExecutesABurnAtItsTaggedTimesAndReaimsEveryAimStep) {
  OrbitExecutive ex;   // aim step 60 s
  EXPECT_TRUE(ex.Receive(Frame(1, TcCommand::kBurnAttitude, 1000 * kS, {3}), 0).accepted);
  EXPECT_TRUE(ex.Receive(Frame(2, TcCommand::kThrusterOn, 1600 * kS, {250, -1}), 0).accepted);
  EXPECT_TRUE(ex.Receive(Frame(3, TcCommand::kThrusterOff, 1850 * kS, {}), 0).accepted);
  EXPECT_EQ(ex.NextWake(), 1000 * kS);
  auto a = ex.Step(1000 * kS, kP, kV, true);
  ASSERT_EQ(a.reports.size(), 1u);
  EXPECT_TRUE(a.reports[0].executed);
  EXPECT_TRUE(a.attitude);
  EXPECT_EQ(ex.mode(), OrbitMode::kBurnAttitude);
  EXPECT_EQ(ex.NextWake(), 1060 * kS);
  for (int64_t t = 1060; t < 1600; t += 60) EXPECT_TRUE(ex.Step(t * kS, kP, kV, true).attitude);
  EXPECT_EQ(ex.NextWake(), 1600 * kS);
  a = ex.Step(1600 * kS, kP, kV, true);
  ASSERT_EQ(a.valves.size(), 1u);
  EXPECT_EQ(a.valves[0].thruster, 3);   // -Z: +Z along +t, thrust against it
  EXPECT_TRUE(a.valves[0].fire);
  EXPECT_DOUBLE_EQ(a.valves[0].duration, 250);
  EXPECT_EQ(ex.mode(), OrbitMode::kBurning);
  for (int64_t t = 1660; t < 1850; t += 60) {
    EXPECT_EQ(ex.NextWake(), t * kS);
    ex.Step(t * kS, kP, kV, true);
  }
  EXPECT_EQ(ex.NextWake(), 1850 * kS);   // the burn's end and THRUSTER_OFF
  a = ex.Step(1850 * kS, kP, kV, true);
  EXPECT_EQ(ex.mode(), OrbitMode::kStandby);
  ASSERT_EQ(a.reports.size(), 1u);
  EXPECT_TRUE(a.reports[0].executed);
  EXPECT_TRUE(a.valves.empty());   // the device closed it by itself at the burn's end
  EXPECT_EQ(ex.NextWake(), OrbitExecutive::kNone);
  EXPECT_EQ(ex.executed(), 3u);
  EXPECT_EQ(ex.burns(), 1u);
}

TEST(OrbitExecutive, ThrusterOnWithoutABurnAttitudeIsNotExecutedAndFiresNothing) {
  OrbitExecutive ex;
  ASSERT_TRUE(ex.Receive(Frame(1, TcCommand::kThrusterOn, 10 * kS, {100, 1}), 0).accepted);
  const auto a = ex.Step(10 * kS, kP, kV, true);
  ASSERT_EQ(a.reports.size(), 1u);
  EXPECT_FALSE(a.reports[0].executed);
  EXPECT_NE(a.reports[0].reason.find("BURN_ATTITUDE"), std::string::npos) << a.reports[0].reason;
  EXPECT_TRUE(a.valves.empty());
  EXPECT_EQ(ex.mode(), OrbitMode::kStandby);
}

TEST(OrbitExecutive, ARejectedFrameChangesNothing) {
  OrbitExecutive ex;
  TcFrame f = Frame(5, TcCommand::kBurnAttitude, 100 * kS, {1});
  f.args[0] = 2;   // CRC no longer matches
  const TcReport r = ex.Receive(f, 0);
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("crc32"), std::string::npos) << r.reason;
  EXPECT_EQ(ex.queue().pending(), 0u);
  EXPECT_EQ(ex.NextWake(), OrbitExecutive::kNone);
  EXPECT_TRUE(ex.Step(100 * kS, kP, kV, true).reports.empty());
}

}  // namespace
}  // namespace satsim::fsw
