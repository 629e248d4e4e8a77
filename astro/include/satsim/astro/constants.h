// Physical constants, one header, each named after the model it comes from.
#pragma once

namespace satsim::constants {

// EGM96 / WGS-84 Earth.
inline constexpr double kEgm96_Mu = 3.986004418e14;        // [m^3/s^2] Earth gravitational parameter
inline constexpr double kEgm96_Re = 6378136.3;             // [m] EGM96 reference radius
inline constexpr double kEgm96_J2 = 1.08262668355e-3;      // [-] unnormalized zonal harmonics J_n = -C_n0
inline constexpr double kEgm96_J3 = -2.53265648533e-6;
inline constexpr double kEgm96_J4 = -1.61962159137e-6;
inline constexpr double kEgm96_J5 = -2.27296082869e-7;
inline constexpr double kEgm96_J6 = 5.40681239107e-7;
inline constexpr double kWgs84_Re = 6378137.0;             // [m] equatorial radius
inline constexpr double kWgs84_Flattening = 1.0 / 298.257223563;   // [-] f of the WGS-84 ellipsoid
inline constexpr double kIers2010_EarthRate = 7.292115e-5; // [rad/s] mean Earth rotation rate

// IGRF-13 main field, epoch 2020.0, degree 1 (the tilted dipole of paper 000).
inline constexpr double kIgrf13_RefRadius = 6371200.0;     // [m] IGRF reference radius a
inline constexpr double kIgrf13_2020_g10 = -29404.8e-9;    // [T]
inline constexpr double kIgrf13_2020_g11 = -1450.9e-9;     // [T]
inline constexpr double kIgrf13_2020_h11 = 4652.5e-9;      // [T]

// Sun and Moon (DE405 / IAU 2012 values).
inline constexpr double kIau2012_AstronomicalUnit = 149597870700.0;   // [m]
inline constexpr double kDe405_MuSun = 1.32712440018e20;             // [m^3/s^2]
inline constexpr double kDe405_MuMoon = 4.902800066e12;              // [m^3/s^2]
inline constexpr double kIau2015_SunRadius = 6.957e8;                // [m] nominal solar radius
inline constexpr double kIers2010_SolarPressure1Au = 4.56e-6;        // [N/m^2] solar radiation pressure at 1 au

// Time.
inline constexpr double kJ2000_JD = 2451545.0;             // [day] Julian date of J2000.0 (TT)
inline constexpr double kSecondsPerDay = 86400.0;
inline constexpr double kTtMinusTai = 32.184;              // [s]

// Standard gravity (CGPM 1901): converts a specific impulse in seconds to an exhaust velocity.
inline constexpr double kStandardGravity = 9.80665;        // [m/s^2] g0

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kDeg = kDegToRad;                   // [rad] one degree: `30 * kDeg`

}  // namespace satsim::constants
