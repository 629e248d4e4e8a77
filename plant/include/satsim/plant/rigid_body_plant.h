// The rigid-body spacecraft plant: translational and rotational motion integrated together by CVODE.
//
// State y = [p_NB_N (3) | v_NB_N (3) | q_NB (4, scalar first) | w_NB_B (3)]
//   dp/dt = v
//   dv/dt = -mu p/|p|^3  [+ J2 zonal acceleration]
//   dq_NB/dt = 1/2 q_NB * (0, w_NB_B)
//   J dw/dt = -w x (J w) + tau_gg + tau_mag,  tau_mag = m_B x b_B (physical law; paper 000 prints -L x B)
//   tau_gg = 3 mu/r^3 o2 x (J o2),  o2 = p/|p| expressed in B (paper 000)
// The quaternion is renormalized (and the integrator restarted) at each step boundary; the drift of
// |q| inside a step is bounded by the tolerances.
// Inputs (held constant over [t_k, t_k+1)): the magnetorquer dipole m_B.
#pragma once

#include <array>
#include <cstdint>

#include "satsim/plant/dipole_field.h"
#include "satsim/plant/epoch.h"
#include "satsim/plant/frames.h"
#include "satsim/plant/ode.h"

namespace satsim::plant {

struct RigidBodyPlantConfig {
  double mu;                       // [m^3/s^2]
  bool j2 = false;                 // J2 zonal acceleration on
  bool gravity_gradient = false;   // gravity-gradient torque on
  bool magnetic_torque = true;     // magnetorquer torque on (needs a dipole input)
  Mat3 J_B = Mat3::Identity();     // [kg m^2] inertia about the centre of mass, body B
  double mass = 1.0;               // [kg]
  double rel_tol = 1e-11;
  double abs_tol_position = 1e-4;  // [m]
  double abs_tol_velocity = 1e-7;  // [m/s]
  double abs_tol_attitude = 1e-12; // [-] quaternion components
  double abs_tol_rate = 1e-13;     // [rad/s]
};

struct RigidBodyState {
  Vec3 p_NB_N;
  Vec3 v_NB_N;
  Quat q_NB;
  Vec3 w_NB_B;
};

struct RigidBodyEnvironment {
  Vec3 b_N;                        // [T]
  Vec3 b_B;                        // [T]
  Vec3 torque_gg_B;                // [N m]
  double gmst;                     // [rad]
};

class RigidBodyPlant {
 public:
  RigidBodyPlant(const RigidBodyPlantConfig& config, const Epoch& epoch, const RigidBodyState& initial);

  // Integrates from the present time to t_ns with the dipole held at m_B [A m^2].
  void AdvanceTo(int64_t t_ns, const Vec3& m_B);

  int64_t time_ns() const { return t_ns_; }
  const RigidBodyState& state() const { return state_; }
  RigidBodyEnvironment EnvironmentNow() const;
  // Total angular momentum about the centre of mass, inertial N [N m s]; rotational kinetic energy [J].
  Vec3 AngularMomentumN() const;
  double RotationalEnergy() const;
  long rhs_evaluations() const { return solver_.rhs_evaluations(); }
  const RigidBodyPlantConfig& config() const { return config_; }

 private:
  void Rhs(double t, const double* y, double* y_dot) const;
  static constexpr int kN = 13;
  RigidBodyPlantConfig config_;
  Epoch epoch_;
  Mat3 J_inv_B_;
  TiltedDipoleField field_;
  OdeSolver solver_;
  int64_t t_ns_ = 0;
  RigidBodyState state_;
  Vec3 m_B_ = Vec3::Zero();
};

}  // namespace satsim::plant
