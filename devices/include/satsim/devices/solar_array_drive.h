// Solar-array drive: a stepper motor turning both panels about body z. Position is counted in steps
// (angle = step_count * step_angle, the position feedback); the drive makes at most step_rate steps
// per second toward its target. For the plant, the steps made over an interval become a constant panel
// rate over that interval (the stepper's individual steps are averaged: the panels' inertia and the
// drive's compliance smooth them). Modes: HOLD (stay), GOTO (to angle_cmd, rounded to whole steps),
// PARK (to park_angle). A command outside [min_angle, max_angle] or not finite is rejected.
#pragma once

#include <cstdint>

#include "satsim/devices/health.h"

namespace satsim::devices {

enum class SadMode { kHold, kGoto, kPark };

struct SadConfig {
  double step_angle = 0.001745329251994;   // [rad] 0.1 deg per step
  double step_rate = 10.0;                 // [steps/s]
  double park_angle = 0.0;                 // [rad]
  double min_angle = -3.141592653589793;   // [rad]
  double max_angle = 3.141592653589793;    // [rad]
  double initial_angle = 0.0;              // [rad] where the panels are at the start
  Health health = Health::kNominal;
  int64_t failure_step_offset = 0;         // [steps] position-feedback error when BIASED
};

class SolarArrayDrive {
 public:
  explicit SolarArrayDrive(const SadConfig& config);
  CommandResult Command(SadMode mode, double angle_cmd);
  // The panel rate [rad/s] held over [t, t + dt); the steps are counted.
  double Output(double dt);
  CommandResult SetHealth(Health h) { return ChangeHealth(&config_.health, h); }
  Health health() const { return config_.health; }
  int64_t step_count() const { return steps_; }
  double angle() const { return steps_ * config_.step_angle; }          // commanded-position angle
  double angle_meas() const;                                           // position feedback
  double rate() const { return rate_; }
  bool moving() const { return steps_ != target_steps_ && !halted(); }
  SadMode mode() const { return mode_; }
  int64_t target_steps() const { return target_steps_; }
  const SadConfig& config() const { return config_; }

 private:
  bool halted() const;
  SadConfig config_;
  SadMode mode_ = SadMode::kHold;
  int64_t steps_ = 0, target_steps_ = 0;
  double step_budget_ = 0;   // fractional steps carried between intervals
  double rate_ = 0;
};

}  // namespace satsim::devices
