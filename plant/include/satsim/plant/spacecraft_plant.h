// The spacecraft plant: orbit and attitude of a gyrostat with two rotating solar panels (paper 000)
// and N single-gimbal control moment gyros (paper 001), integrated together by CVODE.
//
// State y = [p_N (3) | v_N (3) | mass | q_NB (4, scalar first) | w_NB_B (3) | gamma | alpha_1..alpha_N]
// Translation: the force models of orbit_propagator.h (gravity, third bodies, drag, SRP) + thrust.
// Rotation, about the centre of mass, in body axes. Angular momentum
//   K_B = J(gamma) w + 2 Jz gamma_dot e3 + H(alpha),   H = h0 sum_i C_B^{G_i} c2(alpha_i)
//   J(gamma) = J0 + 2 J^p(gamma)    (paper 000; J^p from the panel moments Jx, Jy, Jz)
// and dK/dt + w x K = tau give
//   J(gamma) w_dot = tau - w x K_B + M^p - h0 B(alpha) alpha_dot,
//   M^p = -J'(gamma) gamma_dot w - 2 Jz gamma_ddot e3:
//     M^p_x =  2 gamma_dot [J_d (sin2g w1 - cos2g w2)] ,  M^p_y = -2 gamma_dot [J_d (cos2g w1 + sin2g w2)],
//     M^p_z = -2 Jz gamma_ddot   (J_d = Jx - Jy; the -w x (2 Jz gamma_dot e3) part sits in -w x K_B)
// (derived from d(J(gamma) w)/dt; paper 000's printed M^p has a wrong factor and sign and does not
// conserve momentum -- tested in spacecraft_plant_test.cc.)
// tau = gravity gradient 3 mu/r^3 o2 x J o2 + m x B (magnetorquers) + p_T x F (offset thrust).
// Inputs held over a step: magnetorquer dipole, panel rate, gimbal rates, thrust. A change of the
// panel rate is an impulsive gamma_ddot: the body takes the momentum the panels give up (K conserved).
// Option: ideal attitude (the body follows a commanded attitude exactly; rotation not integrated).
#pragma once

#include <cstdint>
#include <vector>

#include "satsim/astro/dipole_field.h"
#include "satsim/astro/epoch.h"
#include "satsim/astro/frames.h"
#include "satsim/astro/ode.h"
#include "satsim/astro/orbit_propagator.h"

namespace satsim::plant {

// The truth model is built on the shared models (frames, epoch, ephemerides, fields, the integrator).
using namespace satsim::astro;

struct PanelConfig {
  bool present = false;
  double Jx = 0, Jy = 0, Jz = 0;   // [kg m^2] each panel's own moments (paper 000)
};

struct CmgConfig {
  double h0 = 0;                           // [N m s] rotor momentum of every unit
  std::vector<Mat3> C_BG;                  // rotation of gimbal frame G_i into B, one per unit
};

enum class MagneticFieldModel { kTiltedDipole, kIgrf13 };

struct SpacecraftPlantConfig {
  OrbitForces orbit;                       // translational force models
  MagneticFieldModel field = MagneticFieldModel::kTiltedDipole;   // paper 000's dipole, or IGRF-13
  bool gravity_gradient = true;
  bool magnetic_torque = true;
  bool ideal_attitude = false;             // the body follows the commanded attitude exactly
  Mat3 J0_B = Mat3::Identity();            // [kg m^2] inertia with the panels parked, without J^p
  PanelConfig panels;
  CmgConfig cmgs;
  double rel_tol = 1e-11;
  double abs_tol_position = 1e-4, abs_tol_velocity = 1e-7, abs_tol_attitude = 1e-12, abs_tol_rate = 1e-13;
};

struct SpacecraftState {
  Vec3 p_NB_N, v_NB_N;
  double mass = 1;
  Quat q_NB = Quat::Identity();
  Vec3 w_NB_B = Vec3::Zero();
  double panel_angle = 0;                  // gamma [rad]
  std::vector<double> gimbal_angle;        // alpha_i [rad]
};

struct SpacecraftInputs {
  Vec3 m_B = Vec3::Zero();                 // [A m^2] magnetorquer dipole
  double panel_rate = 0;                   // [rad/s]
  std::vector<double> gimbal_rate;         // [rad/s] (empty: all zero)
  Vec3 thrust_B = Vec3::Zero();            // [N] thrust force, body axes
  Vec3 p_thrust_B = Vec3::Zero();          // [m] thrust application point from the centre of mass
  double mass_flow = 0;                    // [kg/s]
  Quat q_NB_cmd = Quat::Identity();        // ideal attitude: the attitude to follow
  Vec3 w_NB_B_cmd = Vec3::Zero();
};

class SpacecraftPlant {
 public:
  SpacecraftPlant(const SpacecraftPlantConfig& config, const Epoch& epoch, const SpacecraftState& initial);
  void AdvanceTo(int64_t t_ns, const SpacecraftInputs& inputs);
  int64_t time_ns() const { return t_ns_; }
  const SpacecraftState& state() const { return state_; }
  // Inertia with the panels at gamma; the panels' and the CMGs' momentum; totals.
  Mat3 Inertia(double gamma) const;
  Vec3 CmgMomentumB(const std::vector<double>& alpha) const;
  Vec3 AngularMomentumN() const;           // [N m s] body + panels + rotors, inertial axes
  double RotationalEnergy() const;         // [J] 1/2 w.J(gamma)w (rigid part)
  Vec3 GravityGradientTorqueB() const;
  Vec3 FieldN() const;                     // [T] geomagnetic field at the spacecraft (the configured model)
  Vec3 SunN() const;                       // [m] Earth centre -> Sun, the same ephemeris the dynamics use
  double SunlitFraction() const;           // [-] with the configured shadow model
  long rhs_evaluations() const { return solver_.rhs_evaluations(); }
  const SpacecraftPlantConfig& config() const { return config_; }

  // Events (ascending node, eclipse entry/exit on the orbit model's shadow) root-found by CVODE
  // since the last call; clears the list.
  std::vector<OrbitEventRecord> TakeEvents();

  // The panel torque M^p of the derivation above (for tests and telemetry).
  Vec3 PanelTorque(double gamma, double gamma_dot, double gamma_ddot, const Vec3& w_B) const;

 private:
  void Rhs(double t, const double* y, double* y_dot) const;
  Vec3 FieldAt(const Vec3& p_N, int64_t t_ns) const;
  void Pack(const SpacecraftState& s, double* y) const;
  SpacecraftState Unpack(const double* y) const;
  int n_cmg() const { return static_cast<int>(config_.cmgs.C_BG.size()); }
  SpacecraftPlantConfig config_;
  Epoch epoch_;
  mutable EphemerisCache ephemeris_;
  TiltedDipoleField field_;
  OdeSolver solver_;
  int64_t t_ns_ = 0;
  SpacecraftState state_;
  SpacecraftInputs inputs_;
  bool have_inputs_ = false;
  std::vector<OrbitEventRecord> events_;
};

}  // namespace satsim::plant
