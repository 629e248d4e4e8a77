// Absolute dates: one epoch type for the whole project (like Orekit's AbsoluteDate).
//
// A scenario gives its epoch in UTC, ISO 8601 ("2026-03-20T12:00:00Z", fractional seconds allowed).
// Sim time is integer nanoseconds since that epoch. Time-scale approximations (docs/frames.md):
//   UT1 = UTC (|UT1-UTC| < 0.9 s: ~14 arcsec of Earth rotation, below the models' accuracy);
//   TT  = UTC + leap seconds + 32.184 s, with the leap-second count given by the scenario
//         (default 37, valid since 2017-01-01).
#pragma once

#include <cstdint>
#include <string>

namespace satsim::astro {

class Epoch {
 public:
  // Throws std::invalid_argument with the reason when `iso_utc` is not a valid ISO 8601 UTC date.
  static Epoch FromIsoUtc(const std::string& iso_utc, int leap_seconds = 37);
  static Epoch FromJulianDateUtc(double jd_utc, int leap_seconds = 37);

  // Days since J2000.0 (2000-01-01 12:00) in UTC (= UT1 here) at sim time t_ns after the epoch.
  double DaysSinceJ2000Utc(int64_t t_ns = 0) const;
  // Julian centuries of TT since J2000.0.
  double CenturiesSinceJ2000Tt(int64_t t_ns = 0) const;
  // Greenwich mean sidereal angle [rad] in [0, 2 pi) (IAU 1982, UT1 = UTC).
  double Gmst(int64_t t_ns = 0) const;
  std::string ToIsoUtc() const;
  // UTC as POSIX time (ns since 1970-01-01T00:00:00Z, no leap seconds) at sim time t_ns after the epoch.
  int64_t UnixTimeNs(int64_t t_ns = 0) const;

 private:
  Epoch(int64_t day_j2000, double sec_of_day, int leap_seconds)
      : day_j2000_(day_j2000), sec_of_day_(sec_of_day), leap_seconds_(leap_seconds) {}
  // Days from J2000.0 noon, split as whole days (from 2000-01-01 12:00 UTC) + seconds of that day.
  int64_t day_j2000_;
  double sec_of_day_;
  int leap_seconds_;
};

// A UTC calendar date and time of day, and POSIX time (ns since 1970-01-01T00:00:00Z, no leap seconds).
struct CivilUtc {
  int year = 1970, month = 1, day = 1;
  int64_t ns_of_day = 0;   // [ns] since midnight
};
CivilUtc CivilFromUnixNs(int64_t unix_ns);
// Throws std::invalid_argument when the date does not exist.
int64_t UnixNsFromCivil(const CivilUtc& c);

}  // namespace satsim::astro
