// Environment models: Earth shadow and atmospheric density.
//
// Shadow (Montenbruck & Gill, Satellite Orbits, 3.4.2): seen from the satellite, the Sun's disc of
// apparent radius a = asin(R_sun/|s - p|) and the Earth's of b = asin(R_E/|p|), with centres c apart.
//   c >= a + b: fully sunlit (1);  c <= b - a: umbra (0);  c < a - b: annular, 1 - b^2/a^2;
//   otherwise penumbra: 1 - A/(pi a^2), A the area of the discs' overlap.
// The cylindrical model: 0 inside the cylinder of radius R_E behind the Earth, 1 outside.
//
// Density: the piecewise exponential model of Vallado (Fundamentals of Astrodynamics, 4th ed.,
// table 8-4), rho = rho0 exp(-(h - h0)/H) from 0 to 1,000 km (static, mean solar activity; above
// 1,000 km the last layer continues). Altitude over a spherical Earth of radius R_E (WGS-84 a).
#pragma once

#include "satsim/astro/frames.h"

namespace satsim::astro {

enum class ShadowModel { kCylindrical, kConical };

// [-] fraction of the Sun's disc visible from p_N (1 sunlit, 0 umbra); s_N the Sun's position [m].
double SunlitFraction(const Vec3& p_N, const Vec3& s_N, ShadowModel model);
// Event function of the shadow boundary: negative inside the shadow (penumbra included for the
// conical model), positive outside, continuous across the boundary.
double ShadowBoundary(const Vec3& p_N, const Vec3& s_N, ShadowModel model);
// [kg/m^3] atmospheric density at altitude h [m] (0 below 0 m is clamped to the sea-level layer).
double ExponentialDensity(double altitude);

}  // namespace satsim::astro
