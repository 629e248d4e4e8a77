// Low-thrust thruster (paper 002): a valve that opens on command and gives `thrust` along u_thrust_B at
// p_BT_B (offset from the centre of mass: a torque), with mass flow thrust / (isp g0). A close command
// before min_on_time has elapsed is accepted and takes effect when it has; a fire command may carry a
// duration after which the valve closes by itself. A fire command with no
// propellant is rejected ("propellant empty"); the valve closes itself when the propellant runs out
// inside an interval (the thrust of that interval is scaled to what was left). BIASED scales the
// thrust by failure_thrust_factor; STUCK keeps the valve as it was; OFF/FAILED close it.
#pragma once

#include <Eigen/Dense>

#include <algorithm>

#include "satsim/astro/constants.h"
#include "satsim/devices/health.h"

namespace satsim::devices {

using constants::kStandardGravity;   // [m/s^2] g0, for specific impulse

struct ThrusterConfig {
  double thrust = 0.1;                 // [N]
  double isp = 1500.0;                 // [s]
  double min_on_time = 1.0;            // [s]
  double propellant_mass = 10.0;       // [kg] at the start
  Eigen::Vector3d u_thrust_B = Eigen::Vector3d::UnitZ();   // [-] thrust direction
  Eigen::Vector3d p_BT_B = Eigen::Vector3d::Zero();        // [m] thrust point from the centre of mass
  Health health = Health::kNominal;
  double failure_thrust_factor = 0.5;  // [-] thrust multiplier when BIASED
};

struct ThrusterOutput {
  double thrust = 0;                   // [N] mean over the interval
  double mass_flow = 0;                // [kg/s] mean over the interval
};

class Thruster {
 public:
  explicit Thruster(const ThrusterConfig& config);
  // fire with duration > 0: the valve closes by itself at t + max(duration, min_on_time).
  CommandResult Command(double t, bool fire, double duration = 0);
  // Applies the closes due at t (a deferred close whose minimum on-time is over, a timed close).
  void Settle(double t);
  // Thrust and mass flow while the valve is as it is now (health factor applied; 0 when closed).
  double thrust_now() const;
  double mass_flow_now() const;
  // Thrust and flow held over [t, t + dt); propellant and on-time accounted.
  ThrusterOutput Output(double t, double dt);
  // The sim time at which the valve must next change by itself (min on-time over, propellant out) or
  // +inf: the device asks to run then.
  double NextChange(double t) const;
  CommandResult SetHealth(Health h);
  Health health() const { return config_.health; }
  bool valve_open() const { return open_; }
  double propellant_mass() const { return propellant_; }
  // A set of thrusters on one tank: the node hands each valve what the others left.
  void set_propellant_mass(double kg) { propellant_ = std::max(0.0, kg); }
  double on_time() const { return on_time_; }
  double impulse() const { return impulse_; }   // [N s] delivered so far
  double mass_flow_open() const { return config_.thrust / (config_.isp * kStandardGravity); }
  const ThrusterConfig& config() const { return config_; }

 private:
  ThrusterConfig config_;
  bool open_ = false;
  bool close_pending_ = false;
  double opened_at_ = 0;
  double close_at_ = 0;   // [s] the timed close (infinite: none)
  double propellant_ = 0, on_time_ = 0, impulse_ = 0;
};

}  // namespace satsim::devices
