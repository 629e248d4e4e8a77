// The CMG slew controller without any node or bus: it commands nothing until it knows orbit, attitude and
// gimbals; a body at rest in the orbital frame plans the slew to the target by exactly the angle between
// them, once; before the slew it holds (error-free start: e0 = 1).
#include "satsim/fsw/cmg_slew_controller.h"

#include <gtest/gtest.h>

#include "satsim/astro/constants.h"
#include "satsim/astro/frames.h"

using namespace satsim;
using namespace satsim::fsw;

TEST(CmgSlewController, PlansTheSlewByTheAngleToTheTargetOnceEveryInputIsKnown) {
  const astro::Epoch epoch = astro::Epoch::FromIsoUtc("2026-03-20T12:00:00Z");
  CmgSlewConfig c;
  c.J = Vec3(10, 12, 8).asDiagonal();
  c.h0 = 5;
  const double angle = 30 * constants::kDeg;
  c.target_q_LB = Quat(Eigen::AngleAxisd(angle, Vec3::UnitX()));
  c.slew_start = 1;
  c.limits.max_rate = 6 * constants::kDeg;
  c.limits.max_accel = 3 * constants::kDeg;
  CmgSlewController ctl(c, epoch);
  EXPECT_FALSE(ctl.Step(0).active);

  // A circular orbit in N; the receiver's fix is its Earth-fixed form (the inverse of the conversion).
  const double r = 7000e3, v = std::sqrt(constants::kEgm96_Mu / r);
  const Vec3 p_N(r, 0, 0), v_N(0, v * std::cos(0.9), v * std::sin(0.9));
  const double gmst = epoch.Gmst(0);
  const Quat q_EN = astro::EarthFixedAttitude(gmst).conjugate();
  const Vec3 w_NE_N(0, 0, constants::kIers2010_EarthRate);
  ctl.OnGnssFix(0, q_EN * p_N, q_EN * (v_N - w_NE_N.cross(p_N)));
  EXPECT_FALSE(ctl.Step(0).active);
  const Quat q_NL = OrbitalFrameL(p_N, v_N);
  ctl.OnAttitude(q_NL, Vec3::Zero());   // at rest in L (the small orbital rate aside)
  EXPECT_FALSE(ctl.Step(0).active);
  ctl.OnGimbals(Gimbals(0.1, -0.1, 0.1, -0.1));
  const auto u = ctl.Step(0);
  ASSERT_TRUE(u.active);
  EXPECT_TRUE(ctl.planned_now());
  EXPECT_NEAR(ctl.slew().angle(), angle, 1e-9);
  EXPECT_TRUE(u.slewing);
  EXPECT_NEAR(u.e0, 1.0, 1e-9);                    // holding the start attitude: no error yet
  ctl.Step(0.05);
  EXPECT_FALSE(ctl.planned_now());                 // planned once
  EXPECT_GE(ctl.slew().duration(), 10.0 - 1e-12);  // never shorter than asked
}
