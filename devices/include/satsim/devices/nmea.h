// NMEA 0183, the text a GNSS receiver speaks on its serial line: what the emulated receiver writes (a
// stand-in for a real unit's output) and what the gnss_nmea_bridge node reads from a real one. No DDS.
//
// One epoch (one fix) is six sentences with the same UTC time, each "$<body>*<XOR checksum, 2 hex>\r\n":
//   GGA  time, latitude, longitude, fix quality (1 GPS fix, 0 none), satellites, HDOP, altitude, geoid
//        separation (0 here: altitudes are WGS-84 ellipsoidal heights), as NMEA 0183 v4.10 gives it
//   RMC  time, status A/V, latitude, longitude, speed over ground [kn], course over ground [deg true], date
//   VTG  course [deg true], speed [kn] and [km/h], mode A/N
//   GSA  mode A, fix type 3 (3D) / 1 (none), the PRNs used (none listed: satsim models no constellation),
//        PDOP, HDOP, VDOP (configured, not modelled)
//   PUBX,00  (u-blox's proprietary position sentence) the vertical velocity, positive down, which standard
//        NMEA lacks: an orbiting receiver's velocity is three-dimensional
//   PASHR (the Ashtech/Trimble attitude sentence) heading [deg true], roll and pitch [deg] of the body in the
//        local north-east-down frame: paper 000 takes its attitude from the GNSS receiver
// Numbers carry more decimals than the classic field widths (latitude minutes to 1e-7, heights to 1 mm,
// speeds to 1e-4, angles to 1e-6 deg); parsers read decimals, and gpsd's gpsdecode decodes them. So sentences
// run past NMEA's 82 characters (u-blox's PUBX,00 always does): at most 160 here.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace satsim::devices::nmea {

// WGS-84 geodetic coordinates: latitude, longitude [rad], height above the ellipsoid [m].
struct Geodetic {
  double lat = 0, lon = 0, h = 0;
};
Eigen::Vector3d EcefFromGeodetic(const Geodetic& g);
Geodetic GeodeticFromEcef(const Eigen::Vector3d& p_E);   // iterated to 1e-12 rad, any height above ~10 km below
// The local north-east-down frame L at a point: R_EL's columns are L's axes (north, east, down) in E.
Eigen::Matrix3d R_EL(const Geodetic& g);

struct Fix {
  int64_t unix_ns = 0;                                  // UTC time of the fix (POSIX ns)
  Eigen::Vector3d p_EB_E = Eigen::Vector3d::Zero();     // [m]
  Eigen::Vector3d v_EB_E = Eigen::Vector3d::Zero();     // [m/s] relative to E
  Eigen::Quaterniond q_EB = Eigen::Quaterniond::Identity();
  bool valid = false;
  int satellites = 12;                                  // (GGA; not modelled)
  double pdop = 1.0, hdop = 1.0, vdop = 1.0;            // (GSA, GGA; not modelled)
};

// "$" body "*" checksum CR LF.
std::string Sentence(const std::string& body);
// The six sentences of one epoch, in the order above. Talker "GP".
std::vector<std::string> EncodeEpoch(const Fix& f);

// Reads a byte stream of sentences, checks each checksum, and assembles epochs: a Fix once GGA, RMC, PUBX,00
// and PASHR of one time are in (VTG and GSA are checked and counted; a receiver without PUBX or PASHR gives
// no vertical velocity or attitude: then `require_*` off makes them zero / identity and the fix still comes).
class Decoder {
 public:
  Decoder(bool require_pubx = true, bool require_attitude = true)
      : require_pubx_(require_pubx), require_attitude_(require_attitude) {}
  void Feed(const uint8_t* data, size_t n);
  std::optional<Fix> Next();
  uint64_t sentences() const { return sentences_; }
  uint64_t checksum_errors() const { return checksum_errors_; }
  uint64_t malformed() const { return malformed_; }     // a good checksum but fields that do not parse
  const std::string& last_error() const { return last_error_; }

 private:
  void Line(const std::string& line);
  bool require_pubx_, require_attitude_;
  std::string partial_;
  std::vector<Fix> ready_;
  struct Pending {
    int64_t ns_of_day = -1;
    bool gga = false, rmc = false, pubx = false, pashr = false;
    Geodetic g;
    bool valid = false;
    int satellites = 0;
    double hdop = 0, sog = 0, cog = 0, v_down = 0, heading = 0, roll = 0, pitch = 0;
    int64_t day_unix_ns = 0;   // midnight of the RMC date
  } p_;
  uint64_t sentences_ = 0, checksum_errors_ = 0, malformed_ = 0;
  std::string last_error_;
};

}  // namespace satsim::devices::nmea
