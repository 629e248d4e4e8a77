#include "satsim/devices/nmea.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "satsim/astro/epoch.h"

namespace satsim::devices::nmea {

namespace {

constexpr double kA = 6378137.0;                  // [m] WGS-84 semi-major axis
constexpr double kF = 1.0 / 298.257223563;        // WGS-84 flattening
constexpr double kE2 = kF * (2.0 - kF);           // first eccentricity squared
constexpr double kKnot = 1852.0 / 3600.0;         // [m/s]
constexpr double kDeg = M_PI / 180.0;
constexpr int64_t kNsPerDay = 86400LL * 1000000000LL;

std::string Printf(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string Printf(const char* fmt, ...) {
  char buf[256];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return buf;
}

uint8_t Checksum(const std::string& body) {
  uint8_t c = 0;
  for (char ch : body) c ^= static_cast<uint8_t>(ch);
  return c;
}

// ddmm.mmmmmmm (latitude, 2 degree digits) or dddmm.mmmmmmm (longitude, 3), then the hemisphere.
std::string Angle(double rad, int degree_digits, char positive, char negative) {
  const double deg = std::abs(rad) / kDeg;
  const long long tenth_micro_minutes = std::llround(deg * 60.0 * 1e7);   // (rounded once: no 60.0000000 minutes)
  const long long d = tenth_micro_minutes / 600000000LL, rest = tenth_micro_minutes % 600000000LL;
  return Printf("%0*lld%02lld.%07lld,%c", degree_digits, d, rest / 10000000LL, rest % 10000000LL, rad < 0 ? negative : positive);
}

std::string TimeOfDay(int64_t unix_ns) {
  const astro::CivilUtc c = astro::CivilFromUnixNs(unix_ns);
  const int64_t ms = c.ns_of_day / 1000000;
  return Printf("%02lld%02lld%02lld.%03lld", static_cast<long long>(ms / 3600000), static_cast<long long>(ms / 60000 % 60),
                static_cast<long long>(ms / 1000 % 60), static_cast<long long>(ms % 1000));
}

double Wrap360(double deg) {
  deg = std::fmod(deg, 360.0);
  return deg < 0 ? deg + 360.0 : deg;
}

// Heading (yaw), pitch, roll of R_LB = Rz(heading) Ry(pitch) Rx(roll) (aerospace z-y-x), in degrees.
Eigen::Vector3d HeadingPitchRoll(const Eigen::Matrix3d& R_LB) {
  const double pitch = -std::asin(std::clamp(R_LB(2, 0), -1.0, 1.0));
  const double heading = std::atan2(R_LB(1, 0), R_LB(0, 0));
  const double roll = std::atan2(R_LB(2, 1), R_LB(2, 2));
  return {Wrap360(heading / kDeg), pitch / kDeg, roll / kDeg};
}

bool Number(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && std::isfinite(*v);
}

// "hhmmss.sss" -> ns of the day.
bool ParseTime(const std::string& s, int64_t* ns) {
  double v;
  if (s.size() < 6 || !Number(s, &v) || v < 0) return false;
  const int h = std::atoi(s.substr(0, 2).c_str()), m = std::atoi(s.substr(2, 2).c_str());
  double sec;
  if (!Number(s.substr(4), &sec) || h > 23 || m > 59 || sec >= 61) return false;
  *ns = (h * 3600LL + m * 60LL) * 1000000000LL + std::llround(sec * 1e9);
  return true;
}

bool ParseAngle(const std::string& value, const std::string& hemi, char positive, char negative, double* rad) {
  double v;
  if (!Number(value, &v) || v < 0 || hemi.size() != 1 || (hemi[0] != positive && hemi[0] != negative)) return false;
  const double deg = std::floor(v / 100.0);
  const double min = v - 100.0 * deg;
  if (min >= 60.0) return false;
  *rad = (deg + min / 60.0) * kDeg * (hemi[0] == negative ? -1 : 1);
  return true;
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == ',') out.emplace_back();
    else out.back() += c;
  }
  return out;
}

}  // namespace

Eigen::Vector3d EcefFromGeodetic(const Geodetic& g) {
  const double n = kA / std::sqrt(1.0 - kE2 * std::sin(g.lat) * std::sin(g.lat));
  return {(n + g.h) * std::cos(g.lat) * std::cos(g.lon), (n + g.h) * std::cos(g.lat) * std::sin(g.lon),
          (n * (1.0 - kE2) + g.h) * std::sin(g.lat)};
}

Geodetic GeodeticFromEcef(const Eigen::Vector3d& p) {
  Geodetic g;
  g.lon = std::atan2(p.y(), p.x());
  const double r = std::hypot(p.x(), p.y());
  double lat = std::atan2(p.z(), r * (1.0 - kE2));
  for (int i = 0; i < 50; ++i) {   // converges to 1e-12 rad in a few iterations
    const double n = kA / std::sqrt(1.0 - kE2 * std::sin(lat) * std::sin(lat));
    const double h = std::abs(std::cos(lat)) > 1e-3 ? r / std::cos(lat) - n : p.z() / std::sin(lat) - n * (1.0 - kE2);
    const double next = std::atan2(p.z(), r * (1.0 - kE2 * n / (n + h)));
    const bool done = std::abs(next - lat) < 1e-14;
    lat = next;
    g.h = h;
    if (done) break;
  }
  g.lat = lat;
  const double n = kA / std::sqrt(1.0 - kE2 * std::sin(lat) * std::sin(lat));
  g.h = std::abs(std::cos(lat)) > 1e-3 ? r / std::cos(lat) - n : p.z() / std::sin(lat) - n * (1.0 - kE2);
  return g;
}

Eigen::Matrix3d R_EL(const Geodetic& g) {
  const double sl = std::sin(g.lat), cl = std::cos(g.lat), so = std::sin(g.lon), co = std::cos(g.lon);
  Eigen::Matrix3d r;
  r.col(0) << -sl * co, -sl * so, cl;    // north
  r.col(1) << -so, co, 0.0;              // east
  r.col(2) << -cl * co, -cl * so, -sl;   // down
  return r;
}

std::string Sentence(const std::string& body) { return Printf("$%s*%02X\r\n", body.c_str(), Checksum(body)); }

std::vector<std::string> EncodeEpoch(const Fix& f) {
  const Geodetic g = GeodeticFromEcef(f.p_EB_E);
  const Eigen::Matrix3d rel = R_EL(g);
  const Eigen::Vector3d v_L = rel.transpose() * f.v_EB_E;
  const double sog = std::hypot(v_L.x(), v_L.y());
  const double cog = Wrap360(std::atan2(v_L.y(), v_L.x()) / kDeg);
  const Eigen::Vector3d hpr = HeadingPitchRoll(rel.transpose() * f.q_EB.normalized().toRotationMatrix());
  const std::string t = TimeOfDay(f.unix_ns), lat = Angle(g.lat, 2, 'N', 'S'), lon = Angle(g.lon, 3, 'E', 'W');
  const astro::CivilUtc c = astro::CivilFromUnixNs(f.unix_ns);
  const int q = f.valid ? 1 : 0;
  return {
      Sentence(Printf("GPGGA,%s,%s,%s,%d,%02d,%.1f,%.3f,M,0.000,M,,", t.c_str(), lat.c_str(), lon.c_str(), q,
                      f.satellites, f.hdop, g.h)),
      Sentence(Printf("GPRMC,%s,%c,%s,%s,%.4f,%.6f,%02d%02d%02d,,,%c", t.c_str(), f.valid ? 'A' : 'V', lat.c_str(),
                      lon.c_str(), sog / kKnot, cog, c.day, c.month, c.year % 100, f.valid ? 'A' : 'N')),
      Sentence(Printf("GPVTG,%.6f,T,,M,%.4f,N,%.4f,K,%c", cog, sog / kKnot, sog * 3.6, f.valid ? 'A' : 'N')),
      Sentence(Printf("GPGSA,A,%d,,,,,,,,,,,,,%.1f,%.1f,%.1f", f.valid ? 3 : 1, f.pdop, f.hdop, f.vdop)),
      Sentence(Printf("PUBX,00,%s,%s,%s,%.3f,%s,1.0,1.0,%.4f,%.6f,%.4f,,%.1f,%.1f,1.0,%d,0,0", t.c_str(), lat.c_str(),
                      lon.c_str(), g.h, f.valid ? "G3" : "NF", sog * 3.6, cog, v_L.z(), f.hdop, f.vdop, f.satellites)),
      Sentence(Printf("PASHR,%s,%.6f,T,%.6f,%.6f,0.000,0.000,0.000,0.000,%d,%d", t.c_str(), hpr[0], hpr[2], hpr[1], q, q)),
  };
}

void Decoder::Feed(const uint8_t* data, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '\n' || c == '\r') {
      if (!partial_.empty()) Line(partial_);
      partial_.clear();
    } else if (c == '$') {
      if (partial_.size() > 1) {   // a new sentence before the end of the last: that one was cut short
        ++malformed_;
        last_error_ = "a sentence cut short: " + partial_.substr(0, 40);
      }
      partial_ = "$";
    } else if (!partial_.empty() && partial_.size() < 160) {
      partial_ += c;
    } else if (partial_.size() >= 160) {
      // NMEA's limit is 82 characters; u-blox's PUBX,00 and these decimals go beyond it, nothing to 160.
      ++malformed_;
      last_error_ = "a sentence longer than 160 characters";
      partial_.clear();
    }
  }
}

std::optional<Fix> Decoder::Next() {
  if (ready_.empty()) return std::nullopt;
  Fix f = ready_.front();
  ready_.erase(ready_.begin());
  return f;
}

void Decoder::Line(const std::string& line) {
  const size_t star = line.rfind('*');
  if (line.size() < 4 || line[0] != '$' || star == std::string::npos || star + 3 != line.size()) {
    ++malformed_;
    last_error_ = "not a sentence: " + line.substr(0, 40);
    return;
  }
  const std::string body = line.substr(1, star - 1);
  char* end = nullptr;
  const long sum = std::strtol(line.substr(star + 1).c_str(), &end, 16);
  if (!end || *end != '\0' || sum != Checksum(body)) {
    ++checksum_errors_;
    last_error_ = "checksum " + line.substr(star + 1) + " does not match " + Printf("%02X", Checksum(body)) + ": " + line.substr(0, 40);
    return;
  }
  ++sentences_;
  const std::vector<std::string> f = Split(body);
  const std::string type = f[0].size() >= 5 && f[0] != "PASHR" && f[0] != "PUBX" ? f[0].substr(2) : f[0];
  const auto bad = [&](const std::string& why) {
    ++malformed_;
    last_error_ = type + ": " + why;
  };
  int64_t ns = -1;
  const auto at = [&](int64_t t) {   // a sentence of another time starts a new epoch
    if (t != p_.ns_of_day) p_ = Pending{}, p_.ns_of_day = t;
  };
  if (type == "GGA") {
    if (f.size() < 15 || !ParseTime(f[1], &ns)) return bad("fields or time");
    Geodetic g;
    double alt, sep = 0, hdop = 0;
    if (!ParseAngle(f[2], f[3], 'N', 'S', &g.lat) || !ParseAngle(f[4], f[5], 'E', 'W', &g.lon) || !Number(f[9], &alt)) {
      return bad("position");
    }
    if (!f[11].empty() && !Number(f[11], &sep)) return bad("geoid separation");
    Number(f[8], &hdop);
    at(ns);
    g.h = alt + sep;   // altitude above the geoid + the geoid's height: above the ellipsoid
    p_.g = g;
    p_.valid = f[6] != "0" && !f[6].empty();
    p_.satellites = std::atoi(f[7].c_str());
    p_.hdop = hdop;
    p_.gga = true;
  } else if (type == "RMC") {
    double sog, cog;
    if (f.size() < 10 || !ParseTime(f[1], &ns) || f[9].size() != 6) return bad("fields, time or date");
    if (!Number(f[7], &sog) || !Number(f[8], &cog)) return bad("speed or course");
    const int day = std::atoi(f[9].substr(0, 2).c_str()), month = std::atoi(f[9].substr(2, 2).c_str());
    const int yy = std::atoi(f[9].substr(4, 2).c_str());
    try {
      p_.day_unix_ns = 0;
      at(ns);
      p_.day_unix_ns = astro::UnixNsFromCivil({yy < 80 ? 2000 + yy : 1900 + yy, month, day, 0});
    } catch (const std::invalid_argument&) {
      return bad("date " + f[9]);
    }
    p_.sog = sog * kKnot;
    p_.cog = cog * kDeg;
    p_.rmc = true;
  } else if (type == "PUBX") {
    double vd;
    // PUBX,00,time,lat,N,lon,E,altRef,navStat,hAcc,vAcc,SOG,COG,vVel,...
    if (f.size() < 14 || f[1] != "00") return;   // other PUBX messages: not position
    if (!ParseTime(f[2], &ns) || !Number(f[13], &vd)) return bad("time or vertical velocity");
    at(ns);
    p_.v_down = vd;
    p_.pubx = true;
  } else if (type == "PASHR") {
    double h, r, pch;
    if (f.size() < 6 || !ParseTime(f[1], &ns) || !Number(f[2], &h) || !Number(f[4], &r) || !Number(f[5], &pch)) {
      return bad("time or angles");
    }
    at(ns);
    p_.heading = h * kDeg;
    p_.roll = r * kDeg;
    p_.pitch = pch * kDeg;
    p_.pashr = true;
  } else {
    return;   // VTG, GSA, and sentences of other kinds: checked (checksum), not needed for the fix
  }
  if (!(p_.gga && p_.rmc && (p_.pubx || !require_pubx_) && (p_.pashr || !require_attitude_))) return;
  Fix fix;
  fix.unix_ns = p_.day_unix_ns + p_.ns_of_day;
  fix.p_EB_E = EcefFromGeodetic(p_.g);
  const Eigen::Matrix3d rel = R_EL(p_.g);
  fix.v_EB_E = rel * Eigen::Vector3d(p_.sog * std::cos(p_.cog), p_.sog * std::sin(p_.cog), p_.v_down);
  const Eigen::Matrix3d R_LB = (Eigen::AngleAxisd(p_.heading, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(p_.pitch, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(p_.roll, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  fix.q_EB = Eigen::Quaterniond(rel * R_LB);
  if (fix.q_EB.w() < 0) fix.q_EB.coeffs() *= -1;   // (the scalar-non-negative representative)
  fix.valid = p_.valid;
  fix.satellites = p_.satellites;
  fix.hdop = p_.hdop;
  ready_.push_back(fix);
  p_ = Pending{};
}

}  // namespace satsim::devices::nmea
