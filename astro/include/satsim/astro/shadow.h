// Earth shadow seen from a satellite.
//
// Shadow (Montenbruck & Gill, Satellite Orbits, 3.4.2): seen from the satellite, the Sun's disc of
// apparent radius a = asin(R_sun/|s - p|) and the Earth's of b = asin(R_E/|p|), with centres c apart.
//   c >= a + b: fully sunlit (1);  c <= b - a: umbra (0);  c < a - b: annular, 1 - b^2/a^2;
//   otherwise penumbra: 1 - A/(pi a^2), A the area of the discs' overlap.
// The cylindrical model: 0 inside the cylinder of radius R_E behind the Earth, 1 outside.
#pragma once

#include "satsim/astro/frames.h"

namespace satsim::astro {

enum class ShadowModel { kCylindrical, kConical };

// [-] fraction of the Sun's disc visible from p_N (1 sunlit, 0 umbra); s_N the Sun's position [m].
double SunlitFraction(const Vec3& p_N, const Vec3& s_N, ShadowModel model);
// Event function of the shadow boundary: negative inside the shadow (penumbra included for the
// conical model), positive outside, continuous across the boundary.
double ShadowBoundary(const Vec3& p_N, const Vec3& s_N, ShadowModel model);

}  // namespace satsim::astro
