#include "satsim/astro/epoch.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "satsim/astro/constants.h"

namespace satsim::astro {
namespace {

// Days from 2000-01-01 (civil) to y-m-d (proleptic Gregorian), Howard Hinnant's days_from_civil.
int64_t DaysFromCivil(int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<int64_t>(doe) - 719468 - 10957;  // 10957 = 1970 -> 2000
}

void CivilFromDays(int64_t z, int64_t& y, unsigned& m, unsigned& d) {
  z += 719468 + 10957;
  const int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  y = static_cast<int64_t>(yoe) + era * 400;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = doy - (153 * mp + 2) / 5 + 1;
  m = mp + (mp < 10 ? 3 : -9);
  y += (m <= 2);
}

}  // namespace

Epoch Epoch::FromIsoUtc(const std::string& iso, int leap_seconds) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0;
  double s = 0.0;
  char tail[8] = {0};
  const int n = std::sscanf(iso.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf%7s", &y, &mo, &d, &h, &mi, &s, tail);
  if (n < 6) {
    throw std::invalid_argument("'" + iso + "' is not an ISO 8601 UTC date (expected YYYY-MM-DDThh:mm:ss[.fff]Z)");
  }
  if (n == 7 && std::string(tail) != "Z") {
    throw std::invalid_argument("'" + iso + "': only UTC dates ending in 'Z' (or no zone) are accepted");
  }
  if (y < 1900 || y > 2200 || mo < 1 || mo > 12 || d < 1 || d > 31 || h < 0 || h > 23 || mi < 0 || mi > 59 ||
      !(s >= 0.0 && s < 61.0)) {
    throw std::invalid_argument("'" + iso + "': a date field is out of range (year 1900..2200)");
  }
  int64_t dummy_y;
  unsigned cm, cd;
  CivilFromDays(DaysFromCivil(y, mo, d), dummy_y, cm, cd);
  if (static_cast<int>(cm) != mo || static_cast<int>(cd) != d) {
    throw std::invalid_argument("'" + iso + "': no such day in that month");
  }
  // J2000.0 is 2000-01-01 12:00: shift the day origin by half a day.
  const int64_t days = DaysFromCivil(y, mo, d);
  double sec = h * 3600.0 + mi * 60.0 + s - 43200.0;
  int64_t day = days;
  if (sec < 0) { sec += 86400.0; day -= 1; }
  return Epoch(day, sec, leap_seconds);
}

Epoch Epoch::FromJulianDateUtc(double jd_utc, int leap_seconds) {
  const double dd = jd_utc - constants::kJ2000_JD;
  const double whole = std::floor(dd);
  return Epoch(static_cast<int64_t>(whole), (dd - whole) * constants::kSecondsPerDay, leap_seconds);
}

double Epoch::DaysSinceJ2000Utc(int64_t t_ns) const {
  return static_cast<double>(day_j2000_) + (sec_of_day_ + static_cast<double>(t_ns) * 1e-9) / constants::kSecondsPerDay;
}

double Epoch::CenturiesSinceJ2000Tt(int64_t t_ns) const {
  const double tt_minus_utc = leap_seconds_ + constants::kTtMinusTai;
  return (DaysSinceJ2000Utc(t_ns) + tt_minus_utc / constants::kSecondsPerDay) / 36525.0;
}

double Epoch::Gmst(int64_t t_ns) const {
  // IAU 1982 (Aoki et al.), GMST in seconds of time, T in Julian centuries of UT1 from J2000.0.
  const double du = DaysSinceJ2000Utc(t_ns);
  const double T = du / 36525.0;
  double gmst_s = 67310.54841 + (876600.0 * 3600.0 + 8640184.812866) * T + 0.093104 * T * T - 6.2e-6 * T * T * T;
  double angle = std::fmod(gmst_s, constants::kSecondsPerDay) / constants::kSecondsPerDay * 2.0 * constants::kPi;
  if (angle < 0) angle += 2.0 * constants::kPi;
  return angle;
}

std::string Epoch::ToIsoUtc() const {
  double sec = sec_of_day_ + 43200.0;
  int64_t day = day_j2000_;
  if (sec >= 86400.0) { sec -= 86400.0; day += 1; }
  int64_t y;
  unsigned m, d;
  CivilFromDays(day, y, m, d);
  const int h = static_cast<int>(sec / 3600.0);
  const int mi = static_cast<int>((sec - h * 3600.0) / 60.0);
  const double s = sec - h * 3600.0 - mi * 60.0;
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04lld-%02u-%02uT%02d:%02d:%06.3fZ", static_cast<long long>(y), m, d, h, mi, s);
  return buf;
}

int64_t Epoch::UnixTimeNs(int64_t t_ns) const {
  // day_j2000_ counts days from 2000-01-01 12:00 UTC, which is POSIX time 946,728,000 s.
  const int64_t whole_s = day_j2000_ * 86400 + 946728000;
  return whole_s * 1000000000 + static_cast<int64_t>(std::llround(sec_of_day_ * 1e9)) + t_ns;
}

CivilUtc CivilFromUnixNs(int64_t unix_ns) {
  constexpr int64_t kNsPerDay = 86400LL * 1000000000LL;
  int64_t days = unix_ns / kNsPerDay, rest = unix_ns % kNsPerDay;
  if (rest < 0) rest += kNsPerDay, days -= 1;
  int64_t y;
  unsigned m, d;
  CivilFromDays(days - 10957, y, m, d);   // (CivilFromDays counts from 2000-01-01)
  return {static_cast<int>(y), static_cast<int>(m), static_cast<int>(d), rest};
}

int64_t UnixNsFromCivil(const CivilUtc& c) {
  if (c.month < 1 || c.month > 12 || c.day < 1 || c.day > 31 || c.ns_of_day < 0 || c.ns_of_day >= 86400LL * 1000000000LL) {
    throw std::invalid_argument("no such UTC date and time");
  }
  const int64_t days = DaysFromCivil(c.year, static_cast<unsigned>(c.month), static_cast<unsigned>(c.day));
  int64_t y;
  unsigned m, d;
  CivilFromDays(days, y, m, d);
  if (static_cast<int>(m) != c.month || static_cast<int>(d) != c.day) throw std::invalid_argument("no such day in that month");
  return (days + 10957) * 86400LL * 1000000000LL + c.ns_of_day;
}

}  // namespace satsim::astro
