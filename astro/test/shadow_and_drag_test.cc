#include "satsim/astro/atmosphere.h"
#include "satsim/astro/shadow.h"

#include <gtest/gtest.h>

#include <cmath>

#include "satsim/astro/constants.h"
#include "satsim/astro/ephemeris.h"
#include "satsim/astro/kepler.h"
#include "satsim/astro/orbit_propagator.h"

using namespace satsim::astro;
using namespace satsim::constants;

// The table is built to be continuous at its layer boundaries: a typo in any value breaks that.
TEST(ExponentialDensity, ContinuousAtLayerBoundariesAndMatchesTheTable) {
  const double bounds_km[] = {25, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 150, 180, 200, 250, 300,
                              350, 400, 450, 500, 600, 700, 800, 900, 1000};
  for (double h : bounds_km) {
    const double below = ExponentialDensity(h * 1e3 - 1e-6), at = ExponentialDensity(h * 1e3);
    EXPECT_NEAR(below / at, 1.0, 0.03) << h << " km";
  }
  EXPECT_NEAR(ExponentialDensity(400e3), 3.725e-12, 1e-16);
  EXPECT_NEAR(ExponentialDensity(0.0), 1.225, 1e-12);
  EXPECT_LT(ExponentialDensity(1200e3), ExponentialDensity(1000e3));
}

// Circular orbit decay by drag: da/dt = -rho (C_D A/m) sqrt(mu a) (polar orbit: the co-rotating
// atmosphere adds only a cross-track wind, a 0.3 % effect on |v_r|).
TEST(OrbitPropagator, DragDecayOfACircularOrbitMatchesTheAnalyticRate) {
  const double a0 = kWgs84_Re + 400e3;
  const CartesianState c = ElementsToCartesian({a0, 0.0, M_PI / 2, 0.0, 0.0, 0.0}, kEgm96_Mu);
  OrbitForces f;
  f.zonal_degree = 0;
  f.drag = true;
  f.drag_area = 2.0;
  f.drag_coefficient = 2.2;
  const double mass = 100.0;
  OrbitPropagator prop(f, Epoch::FromIsoUtc("2026-03-20T12:00:00Z"), {c.p_NB_N, c.v_NB_N, mass}, {1e-12, 1e-5, 1e-8});
  const double t = 86400.0;
  prop.PropagateTo(t);
  const double a1 = CartesianToElements({prop.state().p_NB_N, prop.state().v_NB_N}, kEgm96_Mu).semi_major_axis;
  const double rate = -ExponentialDensity(400e3) * f.drag_coefficient * f.drag_area / mass * std::sqrt(kEgm96_Mu * a0);
  EXPECT_NEAR((a1 - a0) / (rate * t), 1.0, 0.03) << "decay " << a1 - a0 << " m, expected " << rate * t;
}

// Solar radiation pressure pushes away from the Sun with P C_R A/m (1 au/d)^2.
TEST(OrbitPropagator, SolarRadiationPressureAcceleration) {
  const Epoch epoch = Epoch::FromIsoUtc("2026-06-21T12:00:00Z");
  const Vec3 s = SunPositionN(epoch, 0);
  const Vec3 p = 7000e3 * s.normalized().unitOrthogonal() + 3000e3 * s.normalized();   // sunlit
  const Vec3 v = std::sqrt(kEgm96_Mu / p.norm()) * p.normalized().cross(Vec3::UnitZ()).normalized();
  OrbitForces without;
  without.zonal_degree = 0;
  OrbitForces with = without;
  with.srp = true;
  with.srp_area = 100.0;   // a light sail: 100 m^2 for 1 kg
  with.reflectivity = 1.5;
  OrbitPropagator a(without, epoch, {p, v, 1.0}, {1e-13, 1e-7, 1e-10});
  OrbitPropagator b(with, epoch, {p, v, 1.0}, {1e-13, 1e-7, 1e-10});
  const double t = 60.0;
  a.PropagateTo(t);
  b.PropagateTo(t);
  const double d = (s - p).norm();
  const double expected = kIers2010_SolarPressure1Au * 1.5 * 100.0 * std::pow(kIau2012_AstronomicalUnit / d, 2);
  const Vec3 accel = 2.0 * (b.state().p_NB_N - a.state().p_NB_N) / (t * t);
  EXPECT_NEAR(accel.norm() / expected, 1.0, 0.01);
  EXPECT_GT(accel.normalized().dot(-(s - p).normalized()), 0.9999);
}

TEST(Shadow, ConicalModelUmbraPenumbraAndSunlight) {
  const Vec3 s(kIau2012_AstronomicalUnit, 0, 0);
  const double r = 7000e3;
  EXPECT_DOUBLE_EQ(SunlitFraction(Vec3(r, 0, 0), s, ShadowModel::kConical), 1.0);
  EXPECT_DOUBLE_EQ(SunlitFraction(Vec3(-r, 0, 0), s, ShadowModel::kConical), 0.0);
  EXPECT_DOUBLE_EQ(SunlitFraction(Vec3(-r, 0, 0), s, ShadowModel::kCylindrical), 0.0);
  // With the Sun's centre on the Earth's limb about half of its disc shows.
  const double b = std::asin(kWgs84_Re / r);
  const Vec3 limb(-r * std::cos(b), r * std::sin(b), 0);   // seen from here the Earth's limb is at the Sun
  const Vec3 on_limb = limb;
  EXPECT_NEAR(SunlitFraction(on_limb, s, ShadowModel::kConical), 0.5, 0.02);
  // Across the penumbra the fraction rises monotonically from 0 to 1.
  double last = -1;
  for (double ang = b - 0.01; ang <= b + 0.01; ang += 1e-4) {
    const double f = SunlitFraction(Vec3(-r * std::cos(ang), r * std::sin(ang), 0), s, ShadowModel::kConical);
    EXPECT_GE(f, last - 1e-12);
    last = f;
  }
  EXPECT_DOUBLE_EQ(last, 1.0);
  EXPECT_LT(ShadowBoundary(Vec3(-r, 0, 0), s, ShadowModel::kConical), 0);
  EXPECT_GT(ShadowBoundary(Vec3(r, 0, 0), s, ShadowModel::kConical), 0);
}

// The conical model's eclipse (penumbra boundary to penumbra boundary) is longer than the
// cylinder's by about two Sun diameters of travel on each side, seen from the orbit.
TEST(OrbitPropagator, ConicalEclipseIsLongerThanCylindricalByThePenumbra) {
  const double a = kWgs84_Re + 720e3;
  const double n = std::sqrt(kEgm96_Mu / (a * a * a));
  auto duration = [&](ShadowModel m) {
    OrbitForces f;
    f.zonal_degree = 0;
    f.shadow = m;
    OrbitPropagator prop(f, Epoch::FromIsoUtc("2026-03-20T14:46:00Z"),
                         {ElementsToCartesian({a, 0, 0, 0, 0, 0}, kEgm96_Mu).p_NB_N,
                          ElementsToCartesian({a, 0, 0, 0, 0, 0}, kEgm96_Mu).v_NB_N, 100.0});
    std::vector<OrbitEventRecord> ev;
    prop.PropagateTo(2.5 * 2 * M_PI / n, &ev);
    double entry = -1;
    for (const auto& e : ev) {
      if (e.kind == OrbitEventKind::kEclipseEntry) entry = e.t;
      if (e.kind == OrbitEventKind::kEclipseExit && entry >= 0) return e.t - entry;
    }
    return -1.0;
  };
  const double cyl = duration(ShadowModel::kCylindrical), con = duration(ShadowModel::kConical);
  ASSERT_GT(cyl, 0);
  ASSERT_GT(con, 0);
  EXPECT_NEAR(cyl, 2 * std::asin(kWgs84_Re / a) / n, 5.0);
  const double sun_radius = std::asin(kIau2015_SunRadius / kIau2012_AstronomicalUnit);   // ~0.267 deg
  // Penumbra boundary: the Earth's limb touches the Sun's far edge, ~one solar radius beyond the
  // cylinder on each side (the cone's half-angle adds little at LEO).
  EXPECT_GT(con - cyl, 1.0 * sun_radius / n);
  EXPECT_LT(con - cyl, 2 * 2.5 * sun_radius / n);
}
