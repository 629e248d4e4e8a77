// The ground station as a place (site.h): the site's position against Vallado's worked example, the look
// angles against closed forms on the equator (where geodetic and geocentric coincide), the Earth's
// rotation through the window of a point fixed in inertial space, a circular pass's length against its
// closed form, and the one-antenna schedule's rule and invariants.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "satsim/astro/constants.h"
#include "satsim/ground/site.h"

using namespace satsim::ground;
using satsim::astro::Epoch;
using satsim::constants::kDeg;
using satsim::constants::kPi;
using satsim::constants::kWgs84_Re;

namespace {
// The Earth's rotation rate relative to the vernal equinox: 1.00273790935 revolutions per solar day
// (IAU 1982, the GMST expression's first-order rate; Vallado 2013 eq. 3-40).
constexpr double kSiderealRate = 2 * kPi * 1.00273790935 / 86400;

Epoch TestEpoch() { return Epoch::FromIsoUtc("2026-01-01T00:00:00Z"); }

// Elevation mask m, orbit radius r, site on a sphere of radius R: the largest central angle from the
// site at which the spacecraft is in view, lambda = acos(R cos m / r) - m (the triangle centre-site-spacecraft).
double MaxCentralAngle(double R, double r, double mask) { return std::acos(R * std::cos(mask) / r) - mask; }
}  // namespace

TEST(GroundSite, PositionEqualsValladosExample3_1) {
  // Vallado, Fundamentals of Astrodynamics and Applications (5th ed., 2022), example 3-1: Mt. Evans,
  // phi_gd = 39.586667 deg, lambda = -105.64 deg, h = 4,347.6672 m: C = 6,386.8234 km, S = 6,344.0675 km,
  // r_delta = (C + h) cos phi, r_K = (S + h) sin phi (eq. 3-7). Vallado's R = 6,378.1363 km (EGM-96/08), ours
  // WGS-84's 6,378.137 km: C and S scale with R (his e^2 = 0.006694385 is WGS-84's to 5e-12).
  const GroundSite site{39.586667, -105.64, 4347.6672, 0};
  const Vec3 p = SitePosition_E(site);
  const double phi = 39.586667 * kDeg, lam = -105.64 * kDeg, k = kWgs84_Re / 6378136.3;
  EXPECT_NEAR(std::hypot(p.x(), p.y()), (6386823.4 * k + 4347.6672) * std::cos(phi), 0.1);
  EXPECT_NEAR(p.z(), (6344067.5 * k + 4347.6672) * std::sin(phi), 0.1);
  EXPECT_NEAR(std::atan2(p.y(), p.x()), lam, 1e-12);
  // The poles and the equator of the WGS-84 ellipsoid: b = a (1 - f) = 6,356,752.3142 m (NIMA TR8350.2).
  EXPECT_NEAR(SitePosition_E({90, 0, 0, 0}).z(), 6356752.3142, 1e-3);
  EXPECT_NEAR(SitePosition_E({0, 90, 100, 0}).y(), kWgs84_Re + 100, 1e-6);
}

TEST(GroundSite, HorizonFrameIsEastNorthUpAndRightHanded) {
  const GroundSite site{51.5, -0.1, 0, 0};
  const auto R_EH = HorizonToEarthFixed(site);
  EXPECT_NEAR((R_EH.transpose() * R_EH - satsim::astro::Mat3::Identity()).norm(), 0, 1e-15);
  EXPECT_NEAR(R_EH.determinant(), 1, 1e-15);
  EXPECT_GT(R_EH.col(1).z(), 0);                                     // north points towards +z
  EXPECT_NEAR(R_EH.col(0).z(), 0, 1e-15);                            // east is horizontal in E
  // Up is the ellipsoid's normal: perpendicular to the meridian ellipse's tangent at the site.
  const double dphi = 1e-6;
  const Vec3 tangent = SitePosition_E({51.5 + dphi, -0.1, 0, 0}) - SitePosition_E({51.5 - dphi, -0.1, 0, 0});
  EXPECT_NEAR(tangent.normalized().dot(R_EH.col(2)), 0, 1e-7);   // (the geocentric up: 3e-3 here)
}

TEST(GroundSite, LookAnglesOnTheEquatorEqualTheClosedForm) {
  // Site at (0 N, 0 E): up = x_E. A spacecraft at radius r in the equatorial plane, central angle lambda
  // east of the site: elevation = atan2(r cos(lambda) - R, r sin(lambda)), azimuth 90 deg (east), range
  // by the law of cosines. The Earth turned by gmst: the same point written in N.
  const GroundSite site{0, 0, 0, 0};
  const double R = kWgs84_Re, r = R + 800e3;
  for (double gmst : {0.0, 1.0, 4.0}) {
    for (double lambda_deg : {0.5, 5.0, 15.0, 25.0, 27.0, 40.0}) {
      const double lambda = lambda_deg * kDeg;
      const Vec3 p_EB_E(r * std::cos(lambda), r * std::sin(lambda), 0);
      const Vec3 p_NB_N = satsim::astro::EarthFixedAttitude(gmst) * p_EB_E;
      const LookAngles a = LookAnglesOf(site, gmst, p_NB_N);
      EXPECT_NEAR(a.elevation, std::atan2(r * std::cos(lambda) - R, r * std::sin(lambda)), 1e-12) << lambda_deg;
      EXPECT_NEAR(a.azimuth, 90 * kDeg, 1e-12);
      EXPECT_NEAR(a.range, std::sqrt(R * R + r * r - 2 * R * r * std::cos(lambda)), 1e-6);
    }
  }
  // Straight overhead: 90 deg; north of the site on its meridian: azimuth 0; west: 270 deg.
  EXPECT_NEAR(LookAnglesOf(site, 0, Vec3(r, 0, 0)).elevation, 90 * kDeg, 1e-12);
  EXPECT_NEAR(LookAnglesOf(site, 0, Vec3(r * std::cos(0.2), 0, r * std::sin(0.2))).azimuth, 0, 1e-12);
  EXPECT_NEAR(LookAnglesOf(site, 0, Vec3(r * std::cos(0.2), -r * std::sin(0.2), 0)).azimuth, 270 * kDeg, 1e-12);
}

TEST(GroundSite, TheEarthsRotationCarriesTheSiteUnderAnInertialPoint) {
  // A point fixed in N at radius r in the equatorial plane, seen from (0 N, 0 E) with a 10 deg mask: in
  // view while the site's sidereal angle is within lambda_max of the point's right ascension, i.e. for
  // 2 lambda_max / (sidereal rate) once per sidereal day, centred on the time the meridian passes it.
  const Epoch epoch = TestEpoch();
  const GroundSite site{0, 0, 0, 10};
  const double r = 2 * kWgs84_Re, ra = epoch.Gmst(0) + kPi;   // [rad] right ascension: opposite the site at t = 0
  std::vector<TrajectorySample> samples;
  for (double t = 0; t <= 2 * 86400; t += 60) samples.push_back({t, r * Vec3(std::cos(ra), std::sin(ra), 0), Vec3::Zero()});
  const auto windows = FindVisibilityWindows(site, epoch, samples, 1e-3);
  const double length = 2 * MaxCentralAngle(kWgs84_Re, r, 10 * kDeg) / kSiderealRate;
  ASSERT_EQ(windows.size(), 2u);
  for (const auto& w : windows) {
    EXPECT_FALSE(w.starts_in_view || w.ends_in_view);
    EXPECT_NEAR(w.los - w.aos, length, 0.5);   // the GMST rate's higher-order terms: < 0.1 s a day
    const double mid = 0.5 * (w.aos + w.los);
    EXPECT_NEAR(std::remainder(epoch.Gmst(static_cast<int64_t>(mid * 1e9)) - ra, 2 * kPi), 0, 1e-5);
  }
  EXPECT_NEAR(windows[1].aos - windows[0].aos, 2 * kPi / kSiderealRate, 0.5);   // one sidereal day apart
}

TEST(GroundSite, ACircularPassLastsWhatTheGeometrySays) {
  // An equatorial circular orbit at 800 km passing over an equatorial site with a 5 deg mask: each pass
  // lasts 2 lambda_max / (n - sidereal rate) (the Earth turns under the orbit the same way: prograde).
  const Epoch epoch = TestEpoch();
  const GroundSite site{0, 30, 0, 5};
  const double r = kWgs84_Re + 800e3, n = std::sqrt(satsim::constants::kEgm96_Mu / (r * r * r));
  std::vector<TrajectorySample> samples;
  for (double t = 0; t <= 86400; t += 30) {
    const double u = n * t;
    samples.push_back({t, r * Vec3(std::cos(u), std::sin(u), 0), r * n * Vec3(-std::sin(u), std::cos(u), 0)});
  }
  const auto windows = FindVisibilityWindows(site, epoch, samples);
  const double length = 2 * MaxCentralAngle(kWgs84_Re, r, 5 * kDeg) / (n - kSiderealRate);
  ASSERT_GE(windows.size(), 12u);
  for (const auto& w : windows) {
    if (w.starts_in_view || w.ends_in_view) continue;
    EXPECT_NEAR(w.los - w.aos, length, 0.05);
    EXPECT_NEAR(w.max_elevation, 90 * kDeg, 0.01 * kDeg);   // straight overhead (the maximum refined)
    // At AOS and LOS the spacecraft is at the mask.
    for (double t : {w.aos, w.los}) {
      const double el = LookAnglesOf(site, epoch.Gmst(static_cast<int64_t>(t * 1e9)), InterpolatePosition(samples, t)).elevation;
      EXPECT_NEAR(el, 5 * kDeg, 1e-4);
    }
  }
  // The interpolant between samples h = 30 s apart against the exact circle, within the cubic Hermite
  // interpolant's error bound h^4/384 max|p''''| = h^4/384 n^4 r (1.8 cm here).
  const double bound = std::pow(30.0, 4) / 384 * std::pow(n, 4) * r;
  for (double t = 7.5; t < 3000; t += 61) {
    const double u = n * t;
    EXPECT_LT((InterpolatePosition(samples, t) - r * Vec3(std::cos(u), std::sin(u), 0)).norm(), bound) << t;
  }
  EXPECT_THROW(InterpolatePosition(samples, 86401), std::out_of_range);
}

TEST(ContactSchedule, OldestLastContactFirstAndNeverTwoAtOnce) {
  ScheduleRule rule;
  rule.min_contact = 600;
  rule.max_contact = 3600;
  rule.changeover = 100;
  // Spacecraft 1 and 2 in view together over [0, 10000]; 3 alone over [20000, 30000].
  std::vector<SpacecraftVisibility> fleet = {{2, {{0, 10000, 1, false, false}}, -50},
                                             {1, {{0, 10000, 1, false, false}}, -100},
                                             {3, {{20000, 30000, 1, false, false}}}};
  const auto s = ScheduleContacts(fleet, 0, 40000, rule);
  ASSERT_EQ(s.size(), 4u);
  // 1's last contact is older: first; then 2; then 1 again for what is left (4,000 + 2 changeovers).
  EXPECT_EQ(s[0].spacecraft_id, 1);
  EXPECT_DOUBLE_EQ(s[0].start, 0);
  EXPECT_DOUBLE_EQ(s[0].end, 3600);
  EXPECT_EQ(s[1].spacecraft_id, 2);
  EXPECT_DOUBLE_EQ(s[1].start, 3700);
  EXPECT_DOUBLE_EQ(s[1].end, 7300);
  EXPECT_EQ(s[2].spacecraft_id, 1);
  EXPECT_DOUBLE_EQ(s[2].start, 7400);
  EXPECT_DOUBLE_EQ(s[2].end, 10000);   // 2 has no min_contact left at 11,000: 1 keeps the antenna to LOS
  // 3 alone: one contact for its whole window, not cut at max_contact.
  EXPECT_EQ(s[3].spacecraft_id, 3);
  EXPECT_DOUBLE_EQ(s[3].start, 20000);
  EXPECT_DOUBLE_EQ(s[3].end, 30000);
  // Never a contact shorter than min_contact, never one started with less left.
  fleet = {{1, {{0, 500, 1, false, false}, {1000, 1700, 1, false, false}}}};
  const auto short_windows = ScheduleContacts(fleet, 0, 2000, rule);
  ASSERT_EQ(short_windows.size(), 1u);
  EXPECT_DOUBLE_EQ(short_windows[0].start, 1000);
}

TEST(ContactSchedule, RandomWindowsOverAYearNeverServeTwoAtOnce) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> gap(0, 40000), len(100, 30000);
  std::vector<SpacecraftVisibility> fleet;
  for (uint16_t id = 1; id <= 4; ++id) {
    SpacecraftVisibility v{id, {}};
    for (double t = gap(rng); t < 365 * 86400.0;) {
      const double l = len(rng);
      v.windows.push_back({t, t + l, 1, false, false});
      t += l + gap(rng);
    }
    fleet.push_back(v);
  }
  const ScheduleRule rule;
  const auto s = ScheduleContacts(fleet, 0, 365 * 86400.0, rule);
  ASSERT_GT(s.size(), 1000u);
  std::vector<int> served(5, 0);
  for (size_t i = 0; i < s.size(); ++i) {
    ++served[s[i].spacecraft_id];
    EXPECT_GE(s[i].end - s[i].start, rule.min_contact - 1e-9);
    if (i > 0) {
      EXPECT_GE(s[i].start, s[i - 1].end + rule.changeover - 1e-9);
    }
    bool inside = false;   // within one of its own windows
    for (const auto& w : fleet[s[i].spacecraft_id - 1].windows) inside |= (w.aos <= s[i].start && s[i].end <= w.los);
    EXPECT_TRUE(inside) << i;
  }
  for (int id = 1; id <= 4; ++id) EXPECT_GT(served[id], 200) << id;   // nobody starved
}
