// Three magnetorquer rods along the body axes. A command sets the target dipole m_cmd_B; each axis
// saturates at m_max (paper 000: l^m = 50 A m^2). The target holds for `hold` seconds (0: until the
// next command), then drops to zero. With a current lag time_constant > 0 the dipole follows
//   dm/dt = (m_target - m) / time_constant,
// and the dipole handed to the plant for an interval is that response's exact mean over the interval.
// Power per rod is power_at_max (m_i / m_max)^2 (resistive rods: P = I^2 R, m proportional to I);
// energy is its integral. Commands with a non-finite dipole or hold, or a negative hold, are rejected and
// change nothing.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <random>

#include "satsim/devices/health.h"

namespace satsim::devices {

struct MagnetorquerConfig {
  double m_max = 50.0;            // [A m^2] per axis
  double time_constant = 0.0;          // [s] current lag; 0 = instantaneous
  double power_at_max = 5.0;           // [W] per rod at m_max
  double noise_sigma = 0.0;            // [A m^2] dipole noise per axis (drawn once per interval)
  uint64_t seed = 1;
  Health health = Health::kNominal;
  Eigen::Vector3d failure_bias_B = Eigen::Vector3d::Zero();   // [A m^2] when BIASED
  double failure_noise_factor = 10.0;
};

class Magnetorquers {
 public:
  explicit Magnetorquers(const MagnetorquerConfig& config);
  // A command received at sim time t [s].
  CommandResult Command(double t, const Eigen::Vector3d& m_cmd_B, double hold);
  // The dipole [A m^2] the rods produce, on average, over [t, t + dt); accounts energy for it.
  Eigen::Vector3d Output(double t, double dt);
  CommandResult SetHealth(Health h);
  Health health() const { return config_.health; }
  const Eigen::Vector3d& m_applied_B() const { return applied_; }   // mean over the last interval
  const Eigen::Vector3d& m_target_B() const { return target_; }
  double power() const { return power_; }     // [W] mean over the last interval
  double energy() const { return energy_; }   // [J] since the start
  double dipole_impulse() const { return impulse_; }   // [A m^2 s] integral of |m|
  const MagnetorquerConfig& config() const { return config_; }

 private:
  MagnetorquerConfig config_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d state_ = Eigen::Vector3d::Zero();    // lagged dipole at the interval start
  Eigen::Vector3d applied_ = Eigen::Vector3d::Zero();
  double hold_until_ = -1;                 // [s] < 0: no time limit
  double power_ = 0, energy_ = 0, impulse_ = 0;
};

}  // namespace satsim::devices
