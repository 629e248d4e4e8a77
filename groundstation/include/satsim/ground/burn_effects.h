// The building blocks of paper 002's planner: what a transversal burn does to the orbit, and what it
// costs. No DDS.
//
// Gauss's variational equations for a small impulse dv_T along the transversal t (in the orbit plane,
// normal to the radius, positive along the motion) at true anomaly nu, with p = a (1 - e^2),
// h = sqrt(mu p), r = p / (1 + e cos nu):
//   da  = 2 a^2 p / (h r) dv_T
//   de  = ((p + r) cos nu + r e) / h dv_T
//   dr_p = (1 - e) da - a de            (perigee radius; perigee height likewise)
//   dT  = 3/2 T da / a                  (period)
// At the apogee: dr_p = 4 a^2 (1 - e) / h dv_T — the perigee moves most per m/s there, which is why the
// paper corrects h_pi near the apogee and compensates the period near the perigee.
#pragma once

#include "satsim/astro/kepler.h"

namespace satsim::ground {

struct ImpulseEffect {
  double da = 0;        // [m] semi-major axis
  double de = 0;        // [-] eccentricity
  double dr_perigee = 0;   // [m] perigee radius (= perigee height)
  double dperiod = 0;   // [s]
};

ImpulseEffect TransversalImpulseEffect(const astro::OrbitalElements& el, double true_anomaly, double dv_T, double mu);

struct BurnCost {
  double duration = 0;     // [s] at constant thrust
  double propellant = 0;   // [kg]
};
// The rocket equation: dv [m/s] from mass m0 [kg] with thrust F [N] and specific impulse isp [s].
BurnCost BurnCostOf(double dv, double thrust, double isp, double m0);

}  // namespace satsim::ground
