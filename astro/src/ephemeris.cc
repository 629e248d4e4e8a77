#include "satsim/astro/ephemeris.h"

#include <cmath>

#include "satsim/astro/constants.h"

namespace satsim::astro {
namespace {
using constants::kDeg;
double SinD(double deg) { return std::sin(deg * kDeg); }
double CosD(double deg) { return std::cos(deg * kDeg); }
}  // namespace

double MeanObliquity(double T) { return (23.439291 - 0.0130042 * T) * kDeg; }

Vec3 SunPositionN(const Epoch& epoch, int64_t t_ns) {
  const double T = epoch.CenturiesSinceJ2000Tt(t_ns);
  const double mean_longitude = 280.460 + 36000.771 * T;             // [deg]
  const double M = 357.5291092 + 35999.05034 * T;                    // [deg] mean anomaly
  const double lambda = mean_longitude + 1.914666471 * SinD(M) + 0.019994643 * SinD(2 * M);   // ecliptic longitude
  const double r_au = 1.000140612 - 0.016708617 * CosD(M) - 0.000139589 * CosD(2 * M);
  const double eps = MeanObliquity(T);
  const double r = r_au * constants::kIau2012_AstronomicalUnit;
  return r * Vec3(CosD(lambda), std::cos(eps) * SinD(lambda), std::sin(eps) * SinD(lambda));
}

Vec3 MoonPositionN(const Epoch& epoch, int64_t t_ns) {
  const double T = epoch.CenturiesSinceJ2000Tt(t_ns);
  const double lambda = 218.32 + 481267.8813 * T + 6.29 * SinD(134.9 + 477198.85 * T) -
                        1.27 * SinD(259.2 - 413335.38 * T) + 0.66 * SinD(235.7 + 890534.23 * T) +
                        0.21 * SinD(269.9 + 954397.70 * T) - 0.19 * SinD(357.5 + 35999.05 * T) -
                        0.11 * SinD(186.6 + 966404.05 * T);   // [deg] ecliptic longitude
  const double phi = 5.13 * SinD(93.3 + 483202.03 * T) + 0.28 * SinD(228.2 + 960400.87 * T) -
                     0.28 * SinD(318.3 + 6003.18 * T) - 0.17 * SinD(217.6 - 407332.20 * T);   // [deg] latitude
  const double parallax = 0.9508 + 0.0518 * CosD(134.9 + 477198.85 * T) + 0.0095 * CosD(259.2 - 413335.38 * T) +
                          0.0078 * CosD(235.7 + 890534.23 * T) + 0.0028 * CosD(269.9 + 954397.70 * T);   // [deg]
  const double r = constants::kWgs84_Re / SinD(parallax);
  const double eps = MeanObliquity(T);
  const double cl = CosD(lambda), sl = SinD(lambda), cp = CosD(phi), sp = SinD(phi);
  return r * Vec3(cp * cl, std::cos(eps) * cp * sl - std::sin(eps) * sp, std::sin(eps) * cp * sl + std::cos(eps) * sp);
}

EphemerisCache::EphemerisCache(const Epoch& epoch, double node_step) : epoch_(epoch), step_(node_step) {
  for (Node& n : ring_) n.index = INT64_MIN;
}

const EphemerisCache::Node& EphemerisCache::At(int64_t index) {
  Node& n = ring_[static_cast<uint64_t>(index) % 8];
  if (n.index != index) {
    const int64_t t_ns = static_cast<int64_t>(std::llround(static_cast<double>(index) * step_ * 1e9));
    n = {index, SunPositionN(epoch_, t_ns), MoonPositionN(epoch_, t_ns)};
  }
  return n;
}

Vec3 EphemerisCache::Interpolate(double t, bool moon) {
  const double x = t / step_;
  const int64_t k = static_cast<int64_t>(std::floor(x));
  const double u = x - static_cast<double>(k);   // in [0, 1): nodes k-1, k, k+1, k+2 at -1, 0, 1, 2
  const double w[4] = {-u * (u - 1) * (u - 2) / 6, (u + 1) * (u - 1) * (u - 2) / 2, -(u + 1) * u * (u - 2) / 2,
                       (u + 1) * u * (u - 1) / 6};
  Vec3 out = Vec3::Zero();
  for (int i = 0; i < 4; ++i) {
    const Node& n = At(k - 1 + i);
    out += w[i] * (moon ? n.moon : n.sun);
  }
  return out;
}

Vec3 EphemerisCache::Sun(double t) { return Interpolate(t, false); }
Vec3 EphemerisCache::Moon(double t) { return Interpolate(t, true); }

}  // namespace satsim::astro
