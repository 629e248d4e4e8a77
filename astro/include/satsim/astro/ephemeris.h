// Low-precision analytic ephemerides of the Sun and the Moon, in the inertial frame N.
//
// Sun: the Astronomical Almanac's low-precision formula (Vallado, Fundamentals of Astrodynamics,
//      algorithm 29): ~0.01 deg in direction between 1950 and 2050.
// Moon: the Almanac's low-precision series (Vallado algorithm 31): ~0.3 deg in direction, ~1,000 km
//      in distance (enough for third-body accelerations, which scale with the distance cubed).
// Both give coordinates referred to the mean equator and equinox of date; satsim's N is that frame
// with its slow precession (0.014 deg/year) ignored, consistently with GMST (docs/frames.md).
#pragma once

#include <cstdint>

#include "satsim/astro/epoch.h"
#include "satsim/astro/frames.h"

namespace satsim::astro {

// [m] position of the Sun from the Earth's centre, N, at sim time t_ns after the epoch.
Vec3 SunPositionN(const Epoch& epoch, int64_t t_ns);
// [m] position of the Moon from the Earth's centre, N.
Vec3 MoonPositionN(const Epoch& epoch, int64_t t_ns);
// [rad] mean obliquity of the ecliptic (IAU 1980 linear term).
double MeanObliquity(double centuries_tt);

// Sun and Moon positions interpolated (4-point Lagrange, cubic) between nodes every `node_step` s
// of the analytic series above. Node values depend only on their index, so results do not depend
// on the order of the calls (runs stay repeatable). Interpolation error at 1 h nodes: ~1 m for the
// Moon, far below the series' own accuracy. Integrators call the ephemerides at every right-hand
// side evaluation; this makes them ~10x cheaper.
class EphemerisCache {
 public:
  explicit EphemerisCache(const Epoch& epoch, double node_step = 3600.0);
  Vec3 Sun(double t);    // [m] t in s since the epoch
  Vec3 Moon(double t);

 private:
  struct Node { int64_t index; Vec3 sun, moon; };
  const Node& At(int64_t index);
  Vec3 Interpolate(double t, bool moon);
  Epoch epoch_;
  double step_;
  Node ring_[8];
};

}  // namespace satsim::astro
