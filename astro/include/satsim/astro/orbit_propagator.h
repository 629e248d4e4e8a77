// The orbit propagator: translational motion of a spacecraft under switchable force models,
// integrated by CVODE, with events found by root finding. A library of its own (no attitude, no
// DDS): the plant uses it, and the ground station's planner predicts months ahead with it.
//
// State: p_N [m], v_N [m/s], mass [kg].  Forces (each switchable):
//   Earth gravity: point mass + zonal J2..J6 (EGM96) -- ZonalGravity
//   Sun and Moon third-body attraction from the analytic ephemerides (ephemeris.h)
//   drag: a = -1/2 rho(h) C_D A/m |v_r| v_r,  v_r = v - w_E x p (exponential density, atmosphere.h)
//   solar radiation pressure: a = -nu P_1au C_R A/m (1 au/|s - p|)^2 u_(p->s), nu the sunlit fraction
//   thrust: a force held constant between calls (inertial direction), with propellant mass flow
// Events (roots of g(t, y), located to CVODE's tolerance, with the state there):
//   ascending node: z crosses 0 going up;  eclipse entry / exit: the shadow boundary of the chosen
//   model (cylinder, or the penumbra cone of the conical model) -- ShadowBoundary.
#pragma once

#include <memory>
#include <vector>

#include "satsim/astro/atmosphere.h"
#include "satsim/astro/shadow.h"
#include "satsim/astro/ephemeris.h"
#include "satsim/astro/epoch.h"
#include "satsim/astro/frames.h"
#include "satsim/astro/ode.h"

namespace satsim::astro {

struct OrbitForces {
  int zonal_degree = 2;        // 0: point mass; 2..6: zonal harmonics up to J_n
  bool sun = false;            // Sun third-body attraction
  bool moon = false;           // Moon third-body attraction
  bool drag = false;           // atmospheric drag (exponential density, atmosphere co-rotating with the Earth)
  double drag_area = 1.0;      // [m^2] cross-section for drag
  double drag_coefficient = 2.2;   // [-] C_D
  bool srp = false;            // solar radiation pressure (cannonball), scaled by the sunlit fraction
  double srp_area = 1.0;       // [m^2]
  double reflectivity = 1.3;   // [-] C_R
  ShadowModel shadow = ShadowModel::kCylindrical;   // for SRP and the eclipse events
};

struct OrbitIntegratorTolerances {
  double rel_tol = 1e-11;
  double abs_tol_position = 1e-4;   // [m]
  double abs_tol_velocity = 1e-7;   // [m/s]
};

struct OrbitState {
  Vec3 p_NB_N;        // [m]
  Vec3 v_NB_N;        // [m/s]
  double mass;     // [kg]
};

enum class OrbitEventKind { kAscendingNode, kEclipseEntry, kEclipseExit };

struct OrbitEventRecord {
  OrbitEventKind kind;
  double t;            // [s] since the epoch
  OrbitState state;    // the state at the event
};

// [m/s^2] the acceleration of the force models (gravity, third bodies, drag, SRP), thrust excluded,
// at t [s] after the epoch. Shared by the orbit propagator and the spacecraft plant.
Vec3 ForceModelAcceleration(const OrbitForces& forces, EphemerisCache& ephemeris, double t, const Vec3& p_N,
                            const Vec3& v_N, double mass);

class OrbitPropagator {
 public:
  // find_events = false skips the event functions (cheaper long predictions that need no events).
  OrbitPropagator(const OrbitForces& forces, const Epoch& epoch, const OrbitState& initial,
                  const OrbitIntegratorTolerances& tolerances = {}, double t0 = 0.0, bool find_events = true);

  // Thrust force [N] in N and propellant mass flow [kg/s], held from now on (a discontinuity: the
  // integrator restarts). Zero by default.
  void SetThrust(const Vec3& F_thrust_N, double mass_flow);
  // Integrates to t [s]; appends the events passed on the way (in time order) when events != nullptr.
  void PropagateTo(double t, std::vector<OrbitEventRecord>* events = nullptr);

  const OrbitState& state() const { return state_; }
  double time() const { return solver_.time(); }
  long rhs_evaluations() const { return solver_.rhs_evaluations(); }

 private:
  void Rhs(double t, const double* y, double* y_dot) const;
  void Events(double t, const double* y, double* g) const;
  OrbitForces forces_;
  Epoch epoch_;
  mutable EphemerisCache ephemeris_;
  OdeSolver solver_;
  OrbitState state_;
  Vec3 F_thrust_N_ = Vec3::Zero();
  double mass_flow_ = 0.0;
};

}  // namespace satsim::astro
