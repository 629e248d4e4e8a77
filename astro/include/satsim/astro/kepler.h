// Classical orbital elements <-> inertial position and velocity (two-body), and the Kepler solution.
#pragma once

#include "satsim/astro/frames.h"

namespace satsim::astro {

struct OrbitalElements {
  double semi_major_axis;   // [m] a
  double eccentricity;      // [-] e, 0 <= e < 1
  double inclination;       // [rad] i
  double raan;              // [rad] right ascension of the ascending node
  double arg_perigee;       // [rad] argument of perigee
  double true_anomaly;      // [rad]
};

struct CartesianState {
  Vec3 p_NB_N;                 // [m] position, inertial N
  Vec3 v_NB_N;                 // [m/s] velocity, inertial N
};

CartesianState ElementsToCartesian(const OrbitalElements& el, double mu);
OrbitalElements CartesianToElements(const CartesianState& s, double mu);
// Two-body state after dt seconds from s (solves Kepler's equation by Newton iteration).
CartesianState KeplerPropagate(const CartesianState& s, double dt, double mu);

}  // namespace satsim::astro
