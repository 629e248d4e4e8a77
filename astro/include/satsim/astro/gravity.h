// Earth gravity: point mass plus the zonal harmonics J2..J6 (EGM96), and third-body attraction.
//
// Zonal term n (u = z/r, P_n the Legendre polynomial, R the reference radius):
//   a_n = mu J_n R^n / r^(n+2) [ (n+1) P_n(u) r^ - P_n'(u) (z^ - u r^) ]
// (the gradient of -mu/r J_n (R/r)^n P_n(u)); with n = 2 it is the familiar
//   a = -3/2 J2 mu R^2/r^4 [ (1 - 5u^2) x/r, (1 - 5u^2) y/r, (3 - 5u^2) z/r ].
// The zonal field is symmetric about the Earth's axis, so it is evaluated in N directly (no
// precession-nutation: N's z is the Earth's axis, docs/frames.md).
// Third body b at s from the Earth's centre:  a = mu_b ( (s - r)/|s - r|^3 - s/|s|^3 ).
#pragma once

#include "satsim/astro/frames.h"

namespace satsim::astro {

// [m/s^2] point mass and zonal harmonics up to `max_degree` (0 or 1: point mass only; at most 6).
Vec3 ZonalGravity(const Vec3& p_N, double mu, int max_degree);
// [m/s^2] third-body perturbation of a body of parameter mu_b at s_N on a satellite at p_N.
Vec3 ThirdBodyAcceleration(const Vec3& p_N, const Vec3& s_N, double mu_b);

}  // namespace satsim::astro
