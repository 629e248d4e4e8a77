// The digital control of paper 000: the law (7) and the economical magnetorquer law (5).
//
// Law (7), per axis, at the control instants t_r = r T_u:
//   g_{r+1} = k_b g_r + k_c eps_r,      M_r = J k_u (g_r + k_p eps_r).
// The paper does not print k_b, k_c, k_p, k_u. DesignDigitalLaw derives them (docs/safe_mode.md): with
// eps = -phi and the body a double integrator J phi'' = M sampled with a zero-order hold, the closed loop
// has the characteristic polynomial
//   (z - 1)^2 (z - k_b) + a (z + 1)(P z + D),   a = k_u T_u^2 / 2,  P = k_p,  D = k_c - k_p k_b,
// and matching it to (z - p1)(z - p2)(z - p3) = z^3 - s1 z^2 + s2 z - s3 gives the explicit relations
//   k_b = (s1 + s2 + s3 - 3) / 4,   a P = 2 + k_b - s1,   a D = k_b - s3.
// The poles are those of a continuous prototype mapped by z = exp(s T_u): a pair with natural frequency
// w_n and damping zeta, and a real pole at -w_3. k_u = w_n^2 fixes the scale.
#pragma once

#include <Eigen/Dense>

namespace satsim::fsw {

struct DigitalLawPrototype {
  double natural_frequency = 0.0025;  // [rad/s] w_n of the dominant pair
  double damping = 0.9;               // [-] zeta
  double third_pole = 0.01;           // [rad/s] w_3 of the real pole (the filter's)
};

struct DigitalLawGains {
  double k_b = 0, k_c = 0, k_p = 0, k_u = 0;   // k_u [1/s^2], the others [-]
  double T_u = 0;                              // [s]
};

DigitalLawGains DesignDigitalLaw(double T_u, const DigitalLawPrototype& prototype);
// The closed-loop poles (roots of the characteristic polynomial above) of gains, for tests and docs.
Eigen::Vector3cd ClosedLoopPoles(const DigitalLawGains& g);

class DigitalLaw {
 public:
  explicit DigitalLaw(const DigitalLawGains& gains) : g_(gains) {}
  // Required torque M_r [N m] for the error eps_r [rad] with inertia J; advances the filter state.
  Eigen::Vector3d Update(const Eigen::Vector3d& eps, const Eigen::Matrix3d& J);
  void Reset() { state_.setZero(); }
  const Eigen::Vector3d& state() const { return state_; }
  const DigitalLawGains& gains() const { return g_; }

 private:
  DigitalLawGains g_;
  Eigen::Vector3d state_ = Eigen::Vector3d::Zero();   // g_r
};

// Law (5): from the required torque M_r, the unit field b_r and its magnitude B_r [T], the dipole held
// over T_u. Only the part of the impulse dI = T_u M normal to b is produced; if the requested impulse
// lies within acos(c_s) of the field line (|<b, dI/|dI|>| > c_s) the magnetorquers stay off. Each axis
// is limited to m_max. The torque the dipole gives, L x B, equals the normal part of M (before the limit).
struct MtbDecision {
  bool on = false;
  Eigen::Vector3d m_cmd_B = Eigen::Vector3d::Zero();   // [A m^2]
  double alignment = 0;                                 // [-] |<b, dI/|dI|>|
  bool limited = false;                                 // an axis hit m_max (all axes scaled alike)
};
MtbDecision EconomicalDipole(const Eigen::Vector3d& M_B, const Eigen::Vector3d& b_meas_B, double T_u, double m_max,
                             double c_s = 0.7);

}  // namespace satsim::fsw
