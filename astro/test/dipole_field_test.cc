#include "satsim/astro/dipole_field.h"

#include <gtest/gtest.h>

#include "satsim/astro/constants.h"

using namespace satsim::astro;
using satsim::constants::kIgrf13_RefRadius;

// A dipole's field on its axis is twice as strong as on its equator, and points along the axis there;
// on the magnetic equator it is antiparallel to the moment direction; it falls off as 1/r^3.
TEST(TiltedDipole, AxisAndEquatorFieldsFollowTheDipoleLaw) {
  TiltedDipoleField f;
  const Vec3 m = f.dipole_unit_E();
  const double b0 = f.b0();
  EXPECT_NEAR(b0, 29806e-9, 1e-9);   // |(g10, g11, h11)| of IGRF-13 2020 = 29,806 nT
  const Vec3 on_axis = f.FieldE(kIgrf13_RefRadius * m);
  EXPECT_NEAR((on_axis - 2.0 * b0 * m).norm(), 0.0, 1e-15);
  const Vec3 perp = m.unitOrthogonal();
  const Vec3 on_equator = f.FieldE(2.0 * kIgrf13_RefRadius * perp);
  EXPECT_NEAR((on_equator + b0 / 8.0 * m).norm(), 0.0, 1e-15);
  // The geographic north pole has the field pointing down (into the Earth).
  const Vec3 at_north_pole = f.FieldE(Vec3(0, 0, kIgrf13_RefRadius));
  EXPECT_LT(at_north_pole.z(), -50e-6);
}

TEST(TiltedDipole, InertialFieldRotatesWithTheEarth) {
  TiltedDipoleField f;
  const Vec3 p_E(7e6, 1e6, -2e6);
  const double gmst = 1.234;
  const Quat q_NE = EarthFixedAttitude(gmst);
  EXPECT_NEAR((f.FieldN(q_NE * p_E, gmst) - q_NE * f.FieldE(p_E)).norm(), 0.0, 1e-18);
}
