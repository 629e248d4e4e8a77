// Orbit propagation in modified equinoctial elements (Walker, Ireland & Owens 1985): p, f, g, h, k, L,
// integrated with the Gauss variational equations under the same force models as the Cartesian
// propagator (orbit_propagator.h: ForceModelAcceleration). Five elements move slowly and L smoothly, so the
// integrator takes far longer steps for the same along-track accuracy than with position and velocity
// (the Cowell form): what long arcs (years of a Molniya orbit) need. Prograde orbits (inclination < 180 deg),
// e < 1. No events (the Cartesian propagator finds them); no DDS.
//
//   p = a (1 - e^2)                 f = e cos(w + RAAN)       g = e sin(w + RAAN)
//   h = tan(i/2) cos RAAN           k = tan(i/2) sin RAAN     L = RAAN + w + true anomaly
#pragma once

#include "satsim/astro/orbit_propagator.h"

namespace satsim::astro {

struct EquinoctialElements {
  double p = 0;   // [m] semi-latus rectum
  double f = 0, g = 0, h = 0, k = 0;
  double L = 0;   // [rad] true longitude (not wrapped: it grows with every revolution)
};

EquinoctialElements CartesianToEquinoctial(const Vec3& p_N, const Vec3& v_N, double mu);
// Position and velocity in N of the elements (L may be any angle).
void EquinoctialToCartesian(const EquinoctialElements& e, double mu, Vec3* p_N, Vec3* v_N);

// The independent variable is the true longitude L (time is a state): the steps are even in angle, as
// Sundman's regularization makes them, so an eccentric orbit's perigee costs no more than its apogee. Time is
// integrated less the initial mean motion's share, t - t0 - (L - L0) / n0, which stays small over years (a
// tolerance relative to t itself would grow with it). Relative tolerance rel_tol on every state (absolute:
// p rel_tol x 1 km, f, g, h, k rel_tol, time rel_tol x 1,000 s).
class EquinoctialPropagator {
 public:
  EquinoctialPropagator(const OrbitForces& forces, const Epoch& epoch, const OrbitState& initial, double rel_tol = 1e-11,
                        double t0 = 0.0);
  // Thrust force [N] in N and propellant mass flow [kg/s], held from now on (the integrator restarts).
  void SetThrust(const Vec3& F_thrust_N, double mass_flow);
  // Each call restarts the integrator (a new time to find as a root): for long arcs and few stops, not for a
  // plant stepping every second (the Cartesian propagator is that).
  void PropagateTo(double t);
  OrbitState state() const;
  double time() const { return t_; }
  long rhs_evaluations() const { return solver_.rhs_evaluations(); }

 private:
  void Rhs(double L, const double* y, double* y_dot) const;
  double TimeOf(double L, const double* y) const;
  OrbitForces forces_;
  mutable EphemerisCache ephemeris_;
  OdeSolver solver_;
  double y_[7];
  Vec3 F_thrust_N_ = Vec3::Zero();
  double mass_flow_ = 0.0;
  double t0_ = 0, n0_ = 0, L0_ = 0;   // y[5] = t - t0 - (L - L0) / n0
  double t_ = 0, target_t_ = 0;
};

}  // namespace satsim::astro
