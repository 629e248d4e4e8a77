#include "satsim/astro/epoch.h"

#include <gtest/gtest.h>

#include <cmath>

#include "satsim/astro/constants.h"

using satsim::astro::CivilFromUnixNs;
using satsim::astro::CivilUtc;
using satsim::astro::Epoch;
using satsim::astro::UnixNsFromCivil;
using satsim::constants::kPi;

TEST(Epoch, J2000IsDayZero) {
  const Epoch e = Epoch::FromIsoUtc("2000-01-01T12:00:00Z");
  EXPECT_DOUBLE_EQ(e.DaysSinceJ2000Utc(), 0.0);
  EXPECT_NEAR(e.DaysSinceJ2000Utc(86400'000'000'000LL), 1.0, 1e-12);
}

TEST(Epoch, GmstAtJ2000MatchesTheIauValue) {
  // GMST at 2000-01-01 12:00 UT1 = 280.46061837 deg (IAU 1982 constant term).
  const Epoch e = Epoch::FromIsoUtc("2000-01-01T12:00:00Z");
  EXPECT_NEAR(e.Gmst() * 180.0 / kPi, 280.46061837, 1e-6);
}

TEST(Epoch, GmstVallado2013Example3_5) {
  // Vallado, Fundamentals of Astrodynamics, example 3-5: 1992-08-20 12:14 UT1 -> 152.578787886 deg.
  const Epoch e = Epoch::FromIsoUtc("1992-08-20T12:14:00Z");
  EXPECT_NEAR(e.Gmst() * 180.0 / kPi, 152.578787886, 1e-5);
}

TEST(Epoch, SiderealDayIsShorterThanSolarDay) {
  const Epoch e = Epoch::FromIsoUtc("2026-03-20T00:00:00Z");
  const int64_t sidereal_ns = static_cast<int64_t>(86164.0905 * 1e9);
  double d = e.Gmst(sidereal_ns) - e.Gmst(0);
  d = std::remainder(d, 2 * kPi);
  EXPECT_NEAR(d, 0.0, 1e-6);
}

TEST(Epoch, RoundTripIso) {
  EXPECT_EQ(Epoch::FromIsoUtc("2026-03-20T06:30:15.250Z").ToIsoUtc(), "2026-03-20T06:30:15.250Z");
  EXPECT_EQ(Epoch::FromIsoUtc("2024-02-29T23:59:59Z").ToIsoUtc(), "2024-02-29T23:59:59.000Z");
}

TEST(Epoch, RejectsMalformedDates) {
  EXPECT_THROW(Epoch::FromIsoUtc("2026-13-01T00:00:00Z"), std::invalid_argument);
  EXPECT_THROW(Epoch::FromIsoUtc("2023-02-29T00:00:00Z"), std::invalid_argument);
  EXPECT_THROW(Epoch::FromIsoUtc("yesterday"), std::invalid_argument);
  EXPECT_THROW(Epoch::FromIsoUtc("2026-01-01T00:00:00+03"), std::invalid_argument);
}

// POSIX time (the Unix epoch and a known date: 2026-03-20T12:00:00Z = 1,774,008,000 s, from the calendar) and back.
TEST(Epoch, UnixTimeOfKnownDates) {
  EXPECT_EQ(Epoch::FromIsoUtc("1970-01-01T00:00:00Z").UnixTimeNs(), 0);
  EXPECT_EQ(Epoch::FromIsoUtc("2000-01-01T12:00:00Z").UnixTimeNs(), 946728000LL * 1000000000LL);
  EXPECT_EQ(Epoch::FromIsoUtc("2026-03-20T12:00:00Z").UnixTimeNs(1500000000), 1774008001500000000LL);
  const CivilUtc c = CivilFromUnixNs(1774008001500000000LL);
  EXPECT_EQ(c.year, 2026);
  EXPECT_EQ(c.month, 3);
  EXPECT_EQ(c.day, 20);
  EXPECT_EQ(c.ns_of_day, 43201500000000LL);
  EXPECT_EQ(UnixNsFromCivil(c), 1774008001500000000LL);
  EXPECT_EQ(CivilFromUnixNs(951782400LL * 1000000000LL).day, 29);   // 2000-02-29 (a leap day)
  EXPECT_THROW(UnixNsFromCivil({2026, 2, 29, 0}), std::invalid_argument);
}
