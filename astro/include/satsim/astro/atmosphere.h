// Atmospheric density: the piecewise exponential model of Vallado (Fundamentals of Astrodynamics,
// 4th ed., table 8-4), rho = rho0 exp(-(h - h0)/H) from 0 to 1,000 km (static, mean solar activity;
// above 1,000 km the last layer continues). Altitude over a spherical Earth of radius R_E (WGS-84 a).
#pragma once

namespace satsim::astro {

// [kg/m^3] atmospheric density at altitude h [m] (0 below 0 m is clamped to the sea-level layer).
double ExponentialDensity(double altitude);

}  // namespace satsim::astro
