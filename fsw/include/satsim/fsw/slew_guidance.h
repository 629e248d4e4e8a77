// Attitude guidance and tracking for CMG slews (paper 001 takes M(t) from earlier work; docs/cmg.md).
//
// Guidance: an eigen-axis slew from q_LB0 to q_LB1 relative to a reference frame L (the orbital frame
// of the scenario), with the rest-to-rest "versine" profile
//   phi(t) = theta (tau - sin(2 pi tau) / (2 pi)),  tau = (t - t0) / T,
// whose rate 2 theta / T and acceleration 2 pi theta / T^2 peak mid-slew and at the quarter points; T is
// the requested duration, stretched if the rate or acceleration limits (what the CMGs can give) need it.
// Tracking: computed torque plus PD on the error quaternion, for the gyrostat
//   J w' + w x (J w + H) = -dH/dt = M:   M = J (a_ff - w_c^2 e - 2 zeta w_c w_err) + w x (J w + H).
#pragma once

#include "satsim/fsw/attitude_math.h"

namespace satsim::fsw {

struct SlewLimits {
  double max_rate = 0.1;     // [rad/s] about the slew axis
  double max_accel = 0.05;   // [rad/s^2]
};

struct SlewReference {
  Quat q_LR = Quat::Identity();          // reference attitude relative to L
  Vec3 w_LR_R = Vec3::Zero();            // [rad/s]
  Vec3 a_LR_R = Vec3::Zero();            // [rad/s^2]
};

class EigenAxisSlew {
 public:
  EigenAxisSlew() = default;
  EigenAxisSlew(const Quat& q_LB0, const Quat& q_LB1, double t0, double duration, const SlewLimits& limits);
  SlewReference At(double t) const;
  double t0() const { return t0_; }
  double duration() const { return T_; }
  double angle() const { return theta_; }
  const Vec3& axis() const { return axis_; }
  double peak_rate() const { return theta_ > 0 ? 2 * theta_ / T_ : 0; }
  double peak_accel() const { return theta_ > 0 ? 2 * M_PI * theta_ / (T_ * T_) : 0; }
  bool stretched() const { return stretched_; }

 private:
  Quat q0_ = Quat::Identity();
  Vec3 axis_ = Vec3::UnitX();
  double theta_ = 0, t0_ = 0, T_ = 1;
  bool stretched_ = false;
};

struct TrackingGains {
  double bandwidth = 1.5;   // [rad/s] w_c
  double damping = 0.9;     // zeta
};

struct TrackingState {
  Vec3 M = Vec3::Zero();          // [N m] torque the CMGs must produce (dH/dt = -M)
  Vec3 error = Vec3::Zero();      // [rad] 2 vec(q_RB), ~ the rotation vector of B relative to R
  Vec3 w_err_B = Vec3::Zero();    // [rad/s]
};

// q_NL, w_NL_L: the reference frame L (constant rate in L); H_B: the CMG momentum in body axes.
TrackingState TrackingTorque(const Mat3& J, const Quat& q_NB, const Vec3& w_NB_B, const Vec3& H_B, const Quat& q_NL,
                             const Vec3& w_NL_L, const SlewReference& ref, const TrackingGains& gains);

// The orbital frame L of paper 001 (docs/frames.md): z = r/|r| (radial), y = r x v / |r x v| (orbit
// normal), x = y x z (along track). Returns q_NL; *w_NL_L (if given) its rate, (0, |r x v| / r^2, 0).
Quat OrbitalFrameL(const Vec3& p_N, const Vec3& v_N, Vec3* w_NL_L = nullptr);

}  // namespace satsim::fsw
