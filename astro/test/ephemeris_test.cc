#include "satsim/astro/ephemeris.h"

#include <gtest/gtest.h>

#include <cmath>

#include "satsim/astro/constants.h"

using namespace satsim::astro;
using satsim::constants::kDegToRad;

namespace {
struct RaDec {
  double ra_deg, dec_deg;
};
RaDec ToRaDec(const Vec3& p) {
  double ra = std::atan2(p.y(), p.x()) / kDegToRad;
  if (ra < 0) ra += 360;
  return {ra, std::asin(p.z() / p.norm()) / kDegToRad};
}
double AngleDiffDeg(double a, double b) { return std::remainder(a - b, 360.0); }
}  // namespace

// At the equinoxes and solstices of 2024 (USNO times, UTC, to the minute) the Sun's right ascension is
// 0, 90, 180, 270 deg and its declination 0 or +-obliquity (mean obliquity of date 23.4362 deg).
TEST(SunEphemeris, EquinoxesAndSolsticesOf2024) {
  struct Case { const char* utc; double ra, dec; };
  const double eps = 23.4362;
  const Case cases[] = {{"2024-03-20T03:06:00Z", 0, 0},
                        {"2024-06-20T20:51:00Z", 90, eps},
                        {"2024-09-22T12:44:00Z", 180, 0},
                        {"2024-12-21T09:21:00Z", 270, -eps}};
  for (const Case& c : cases) {
    const RaDec s = ToRaDec(SunPositionN(Epoch::FromIsoUtc(c.utc), 0));
    EXPECT_NEAR(AngleDiffDeg(s.ra_deg, c.ra), 0.0, 0.01) << c.utc;
    EXPECT_NEAR(s.dec_deg, c.dec, 0.01) << c.utc;
  }
}

TEST(SunEphemeris, DistanceAtPerihelionAndAphelion) {
  // 2024 perihelion Jan 3 (0.98331 au), aphelion Jul 5 (1.01673 au).
  const double au = satsim::constants::kIau2012_AstronomicalUnit;
  EXPECT_NEAR(SunPositionN(Epoch::FromIsoUtc("2024-01-03T00:39:00Z"), 0).norm() / au, 0.98331, 2e-4);
  EXPECT_NEAR(SunPositionN(Epoch::FromIsoUtc("2024-07-05T05:06:00Z"), 0).norm() / au, 1.01673, 2e-4);
}

// The Moon stays between perigee and apogee distances and returns to the same ecliptic longitude
// after one sidereal month (27.3217 days), within the series' accuracy.
TEST(MoonEphemeris, DistanceBoundsAndSiderealMonth) {
  const Epoch e = Epoch::FromIsoUtc("2026-01-01T00:00:00Z");
  for (int h = 0; h < 24 * 60; h += 6) {
    const double r = MoonPositionN(e, int64_t(h) * 3600'000'000'000LL).norm();
    EXPECT_GT(r, 355.0e6);
    EXPECT_LT(r, 407.5e6);
  }
  const Vec3 m0 = MoonPositionN(e, 0).normalized();
  const Vec3 m1 = MoonPositionN(e, static_cast<int64_t>(27.321661 * 86400e9)).normalized();
  EXPECT_LT(std::acos(std::clamp(m0.dot(m1), -1.0, 1.0)) / kDegToRad, 1.5);
}

// The interpolating cache agrees with the series (cubic between hourly nodes), whatever the call order.
TEST(EphemerisCache, MatchesTheSeriesAndIsOrderIndependent) {
  const Epoch e = Epoch::FromIsoUtc("2026-05-01T00:00:00Z");
  EphemerisCache a(e), b(e);
  double worst_moon = 0, worst_sun = 0;
  for (double t = 0; t < 30 * 86400.0; t += 1234.5) {
    const int64_t ns = static_cast<int64_t>(std::llround(t * 1e9));
    worst_moon = std::max(worst_moon, (a.Moon(t) - MoonPositionN(e, ns)).norm());
    worst_sun = std::max(worst_sun, (a.Sun(t) - SunPositionN(e, ns)).norm());
  }
  EXPECT_LT(worst_moon, 20.0);    // [m] of 384,000 km
  EXPECT_LT(worst_sun, 100.0);    // [m] of 1 au
  // Backwards and out of order: bit-identical values.
  const double t = 12345.678;
  (void)b.Moon(20 * 86400.0);
  EXPECT_EQ(b.Moon(t), a.Moon(t));
  EXPECT_EQ(b.Sun(t), a.Sun(t));
}
