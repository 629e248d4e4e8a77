// The safe-mode sequence with synthetic sensor data (a Kepler orbit and a body held 5 deg off the Sun
// target, so that the law asks for torque): orbit counting from GNSS, stage transitions on the
// paper's schedule, magnetorquers off in eclipse and during the alignment skip, the dipole limit, the
// panel turn at orbit 7 toward the orbit-mean Sun in body axes.
#include "satsim/fsw/safe_mode.h"

#include <gtest/gtest.h>

#include <cmath>

#include "satsim/astro/constants.h"
#include "satsim/astro/dipole_field.h"
#include "satsim/astro/shadow.h"
#include "satsim/astro/ephemeris.h"
#include "satsim/astro/kepler.h"

using namespace satsim;
using namespace satsim::fsw;

namespace {

struct Trace {
  std::vector<int> stage_at_orbit_start;   // index = orbit number
  int eclipse_dipoles = 0, sunlit_commands = 0, sunlit_on = 0, sad_goto = 0, sad_park = 0;
  double max_abs_dipole = 0, gamma = 0;
  SafeModeStatus final;
};

Trace Fly(SafeModeConfig c, double orbits, PanelReference ref) {
  c.panel_reference = ref;
  c.retarget = Retarget::kSun;
  SafeMode fsw(c);
  const astro::Epoch epoch = astro::Epoch::FromIsoUtc(c.epoch_utc);
  astro::OrbitalElements el{};
  el.semi_major_axis = constants::kWgs84_Re + 720e3;
  el.inclination = 98.26 * constants::kDegToRad;
  el.raan = 157.5 * constants::kDegToRad;
  const astro::CartesianState s0 = astro::ElementsToCartesian(el, constants::kEgm96_Mu);
  const double period = 2 * M_PI * std::sqrt(std::pow(el.semi_major_axis, 3) / constants::kEgm96_Mu);
  const Quat offset(Eigen::AngleAxisd(5.0 * constants::kDegToRad, Eigen::Vector3d(1, 1, 0).normalized()));
  const astro::TiltedDipoleField field;
  Trace tr;
  tr.stage_at_orbit_start.assign(40, -1);
  int last_orbit = 0;
  for (int k = 0; k <= static_cast<int>(orbits * period); ++k) {
    const double t = k;
    const int64_t t_ns = static_cast<int64_t>(k) * 1'000'000'000LL;
    const astro::CartesianState s = astro::KeplerPropagate(s0, t, constants::kEgm96_Mu);
    const Eigen::Vector3d sun = astro::SunPositionN(epoch, t_ns);
    const Quat q_NB = SunTargetAttitude(sun.normalized(), s.p_NB_N.cross(s.v_NB_N).normalized()) * offset;
    const double gmst = epoch.Gmst(t_ns);
    const Quat q_NE(Eigen::AngleAxisd(gmst, Eigen::Vector3d::UnitZ()));
    SafeModeTick tick;
    tick.t = t;
    tick.gnss_valid = true;
    tick.p_EB_E = q_NE.conjugate() * s.p_NB_N;
    tick.v_EB_E = q_NE.conjugate() * (s.v_NB_N - Eigen::Vector3d(0, 0, constants::kIers2010_EarthRate).cross(s.p_NB_N));
    tick.q_EB = q_NE.conjugate() * q_NB;
    tick.mag_valid = true;
    tick.b_meas_B = q_NB.conjugate() * field.FieldN(s.p_NB_N, gmst);
    tick.panel_angle_meas = tr.gamma;
    const SafeModeCommands cmd = fsw.Step(tick);
    const SafeModeStatus& st = fsw.status();
    if (st.orbit != last_orbit) {
      tr.stage_at_orbit_start[st.orbit] = static_cast<int>(st.stage);
      last_orbit = st.orbit;
    }
    if (cmd.send_sad) {
      if (cmd.sad_park) ++tr.sad_park; else ++tr.sad_goto;
      if (!cmd.sad_park) tr.gamma = cmd.panel_angle;   // an ideal drive
    }
    if (cmd.send_mtb) {
      tr.max_abs_dipole = std::max(tr.max_abs_dipole, cmd.m_cmd_B.cwiseAbs().maxCoeff());
      // Sunlit over the whole hold interval, by the truth model?
      bool sunlit = true;
      for (double dt = 0; dt <= cmd.hold; dt += 1.0) {
        const astro::CartesianState sf = astro::KeplerPropagate(s0, t + dt, constants::kEgm96_Mu);
        const int64_t ns = t_ns + static_cast<int64_t>(dt * 1e9);
        if (astro::SunlitFraction(sf.p_NB_N, astro::SunPositionN(epoch, ns), astro::ShadowModel::kConical) < 1) sunlit = false;
      }
      if (st.stage != SafeStage::kRateDamping) {
        if (!sunlit && cmd.m_cmd_B.norm() > 0) ++tr.eclipse_dipoles;
        if (sunlit) ++tr.sunlit_commands;
        if (sunlit && cmd.m_cmd_B.norm() > 0) ++tr.sunlit_on;
      }
    }
  }
  tr.final = fsw.status();
  return tr;
}

SafeModeConfig Config() {
  SafeModeConfig c;
  c.epoch_utc = "2026-03-20T12:00:00Z";
  return c;
}

}  // namespace

TEST(SafeMode, StagesFollowThePapersSchedule) {
  const Trace tr = Fly(Config(), 7.2, PanelReference::kMeanSun);
  // Orbit 1 from the start; one ascending node per orbit: 8 orbits begun after 7.2 periods.
  EXPECT_EQ(tr.final.orbit, 8);
  EXPECT_GE(tr.final.damping_end_time, 15.0);   // the 16 s rate window first
  EXPECT_LE(tr.final.damping_end_time, 33.0);
  // e0 = cos(2.5 deg) every orbit: stage 1 is over at the start of orbit 2, but stage 2 waits for orbit 4.
  EXPECT_EQ(tr.final.stage1_end_orbit, 2);
  EXPECT_EQ(tr.stage_at_orbit_start[2], 1);
  EXPECT_EQ(tr.stage_at_orbit_start[4], 2);
  EXPECT_EQ(tr.stage_at_orbit_start[6], 2);
  EXPECT_EQ(tr.stage_at_orbit_start[7], 3);
  EXPECT_EQ(tr.final.panel_turn_orbit, 7);
  EXPECT_NEAR(tr.final.e0_orbit_mean, std::cos(2.5 * M_PI / 180), 1e-6);
}

TEST(SafeMode, MagnetorquersOnlyInSunlightAndWithinTheLimit) {
  const Trace tr = Fly(Config(), 3.0, PanelReference::kMeanSun);
  EXPECT_EQ(tr.eclipse_dipoles, 0);
  EXPECT_GT(tr.sunlit_on, tr.sunlit_commands / 4);   // it does work in sunlight
  EXPECT_LT(tr.sunlit_on, tr.sunlit_commands);       // and skips when the request lies along the field
  EXPECT_LE(tr.max_abs_dipole, 50.0 + 1e-12);
  EXPECT_EQ(tr.sad_park, 1);   // safe-mode entry parks the panels
}

// The body sits 5 deg off the target about (1,1,0): the mean Sun in body axes is off +y by that rotation,
// and gamma = atan2(-s_x, s_y) turns the panel normal toward it. The literal formula (mean b2 in body
// axes) gives no turn for a body that does not move relative to its own mean.
TEST(SafeMode, PanelTurnAimsAtTheOrbitMeanSun) {
  const Trace aim = Fly(Config(), 6.05, PanelReference::kMeanSun);
  const Quat offset(Eigen::AngleAxisd(5.0 * M_PI / 180, Eigen::Vector3d(1, 1, 0).normalized()));
  const Eigen::Vector3d s_B = offset.conjugate() * Eigen::Vector3d::UnitY();
  EXPECT_EQ(aim.sad_goto, 1);
  EXPECT_NEAR(aim.gamma, std::atan2(-s_B.x(), s_B.y()), 0.2 * M_PI / 180);
  const Trace literal = Fly(Config(), 6.05, PanelReference::kMeanB2);
  EXPECT_NEAR(literal.gamma, 0.0, 0.05 * M_PI / 180);
}
