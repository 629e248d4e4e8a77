// NMEA 0183 (devices/nmea.h): the checksum of published sentences, WGS-84 geodetic conversions against their
// closed forms, an orbital fix through sentences and back, and gpsd's own decoder (gpsdecode, Debian's
// gpsd-clients) reading what the emulated receiver writes.
#include "satsim/devices/nmea.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <string>

#include "satsim/astro/epoch.h"

using namespace satsim::devices::nmea;
using Eigen::Vector3d;

namespace {
constexpr double kDeg = M_PI / 180.0;

Fix OrbitalFix() {   // 720 km up over the South Pacific, moving at orbital speed, tumbling
  Fix f;
  f.unix_ns = satsim::astro::Epoch::FromIsoUtc("2026-03-20T12:00:00Z").UnixTimeNs(1500000000);   // +1.5 s
  Geodetic g{-37.25 * kDeg, -151.5 * kDeg, 720e3};
  f.p_EB_E = EcefFromGeodetic(g);
  f.v_EB_E = R_EL(g) * Vector3d(-6500.0, 3200.0, -45.0);   // north, east, down
  f.q_EB = Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Vector3d(0.3, -0.5, 0.8).normalized()));
  f.valid = true;
  return f;
}

std::vector<Fix> Decode(const std::vector<std::string>& sentences, Decoder& d) {
  for (const auto& s : sentences) d.Feed(reinterpret_cast<const uint8_t*>(s.data()), s.size());
  std::vector<Fix> out;
  while (auto f = d.Next()) out.push_back(*f);
  return out;
}
}  // namespace

// The checksums of the GGA and RMC examples every NMEA reference quotes (e.g. gpsd's "NMEA 0183 revealed").
TEST(Nmea, ChecksumsOfThePublishedExamples) {
  EXPECT_EQ(Sentence("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n");
  EXPECT_EQ(Sentence("GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W"),
            "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\r\n");
}

TEST(Nmea, GeodeticAgainstClosedForms) {
  const double a = 6378137.0, b = a * (1 - 1 / 298.257223563);
  EXPECT_NEAR((EcefFromGeodetic({0, 0, 0}) - Vector3d(a, 0, 0)).norm(), 0, 1e-9);
  EXPECT_NEAR((EcefFromGeodetic({90 * kDeg, 0, 0}) - Vector3d(0, 0, b)).norm(), 0, 1e-6);
  EXPECT_NEAR((EcefFromGeodetic({0, 90 * kDeg, 1000}) - Vector3d(0, a + 1000, 0)).norm(), 0, 1e-6);
  for (double lat : {-89.9999, -45.0, 0.0, 12.5, 60.0, 89.9999}) {
    for (double lon : {-179.9, -30.0, 0.0, 100.0, 180.0}) {
      for (double h : {-100.0, 0.0, 720e3, 40000e3}) {
        const Geodetic g{lat * kDeg, lon * kDeg, h};
        const Geodetic back = GeodeticFromEcef(EcefFromGeodetic(g));
        EXPECT_NEAR(back.lat, g.lat, 1e-11) << lat << " " << lon << " " << h;
        EXPECT_NEAR(std::remainder(back.lon - g.lon, 2 * M_PI), 0, 1e-11);
        EXPECT_NEAR(back.h, h, 1e-5);
      }
    }
  }
  // North-east-down: orthonormal, right-handed, down toward the Earth's centre at the equator.
  const Eigen::Matrix3d r = R_EL({30 * kDeg, 45 * kDeg, 0});
  EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0, 1e-15);
  EXPECT_NEAR(r.determinant(), 1, 1e-15);
  EXPECT_NEAR((R_EL({0, 0, 0}).col(2) - Vector3d(-1, 0, 0)).norm(), 0, 1e-15);
}

// Sentences and back: position to 1 mm, velocity to 1 mm/s, attitude to 1e-6 rad, time to the millisecond.
TEST(Nmea, AnOrbitalFixThroughSentencesAndBack) {
  const Fix f = OrbitalFix();
  const auto sentences = EncodeEpoch(f);
  ASSERT_EQ(sentences.size(), 6u);
  for (const auto& s : sentences) EXPECT_LE(s.size(), 160u) << s;
  Decoder d;
  const auto fixes = Decode(sentences, d);
  ASSERT_EQ(fixes.size(), 1u) << d.last_error();
  EXPECT_EQ(d.sentences(), 6u);
  EXPECT_EQ(d.checksum_errors() + d.malformed(), 0u) << d.last_error();
  const Fix& g = fixes[0];
  EXPECT_EQ(g.unix_ns, f.unix_ns);
  EXPECT_TRUE(g.valid);
  EXPECT_LT((g.p_EB_E - f.p_EB_E).norm(), 1e-3);
  EXPECT_LT((g.v_EB_E - f.v_EB_E).norm(), 1e-3);
  EXPECT_LT(g.q_EB.angularDistance(f.q_EB), 1e-6);
}

TEST(Nmea, BadChecksumsGarbageAndTruncationAreCountedNotDecoded) {
  auto sentences = EncodeEpoch(OrbitalFix());
  std::string gga = sentences[0];
  gga[10] = gga[10] == '1' ? '2' : '1';   // one character changed, checksum kept
  Decoder d;
  const std::string garbage = "\x01\xff garbage $GPGGA,trunc";
  d.Feed(reinterpret_cast<const uint8_t*>(garbage.data()), garbage.size());
  auto fixes = Decode({gga, sentences[1], sentences[4], sentences[5]}, d);
  EXPECT_TRUE(fixes.empty());
  EXPECT_EQ(d.checksum_errors(), 1u);
  EXPECT_GE(d.malformed(), 1u);   // the truncated sentence
  // The next good epoch decodes.
  fixes = Decode(EncodeEpoch(OrbitalFix()), d);
  EXPECT_EQ(fixes.size(), 1u);
}

// gpsd's decoder reads the emulated receiver's sentences to the same time, position, speed and course.
TEST(Nmea, GpsdDecodesTheSentencesToTheSameFix) {
  const Fix f = OrbitalFix();
  const std::string path = ::testing::TempDir() + "/satsim_nmea_" + std::to_string(::getpid()) + ".txt";
  {
    std::ofstream out(path);
    for (int i = 0; i < 3; ++i) {   // (a few epochs: gpsd reports at the end of a cycle)
      Fix e = f;
      e.unix_ns += i * 1000000000LL;
      for (const auto& s : EncodeEpoch(e)) out << s;
    }
  }
  FILE* p = ::popen(("gpsdecode < " + path + " 2>&1").c_str(), "r");
  ASSERT_NE(p, nullptr) << "gpsdecode (Debian: gpsd-clients) must be installed: scripts/setup.sh installs it";
  std::string json;
  char buf[4096];
  while (size_t n = std::fread(buf, 1, sizeof buf, p)) json.append(buf, n);
  const int rc = ::pclose(p);
  ASSERT_EQ(rc, 0) << json;
  std::smatch m;
  const std::regex tpv(R"re(\{"class":"TPV".*?"time":"([^"]+)".*?"lat":([-0-9.]+),"lon":([-0-9.]+),"altHAE":([-0-9.]+).*?"track":([-0-9.]+).*?"speed":([-0-9.]+))re");
  ASSERT_TRUE(std::regex_search(json, m, tpv)) << json;
  const Geodetic g = GeodeticFromEcef(f.p_EB_E);
  const Vector3d v_L = R_EL(g).transpose() * f.v_EB_E;
  // (gpsd reports an epoch when the next begins: any of the three, all at the same place.)
  EXPECT_TRUE(m[1].str() == "2026-03-20T12:00:01.500Z" || m[1].str() == "2026-03-20T12:00:02.500Z" ||
              m[1].str() == "2026-03-20T12:00:03.500Z") << m[1].str();
  EXPECT_NEAR(std::stod(m[2]), g.lat / kDeg, 1e-7);
  EXPECT_NEAR(std::stod(m[3]), g.lon / kDeg, 1e-7);
  EXPECT_NEAR(std::stod(m[4]), g.h, 1e-3);
  EXPECT_NEAR(std::stod(m[5]), std::fmod(std::atan2(v_L.y(), v_L.x()) / kDeg + 360.0, 360.0), 1e-3);
  EXPECT_NEAR(std::stod(m[6]), std::hypot(v_L.x(), v_L.y()), 1e-2);
  std::remove(path.c_str());
}
