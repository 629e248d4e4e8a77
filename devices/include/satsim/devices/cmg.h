// A cluster of N single-gimbal control moment gyros. The command is a gimbal rate per unit; a command
// above max_rate, with a wrong number of units, or not finite is rejected and the previous command stays.
// Each interval the gimbal rate moves toward the command by at most max_accel * dt and is then held
// over the interval (zero-order hold of the rate handed to the plant). The gimbal angle sensor reports
// the true angle with white noise and quantization. Rotor momentum h0 is constant (rotor speed loop
// ideal). STUCK: the gimbal rates frozen at their value at failure; OFF/FAILED: gimbals stop (rate 0).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "satsim/devices/health.h"

namespace satsim::devices {

struct CmgConfig {
  int count = 4;
  double h0 = 5.0;                     // [N m s] rotor angular momentum of each unit
  double max_rate = 1.0;               // [rad/s] gimbal-rate limit
  double max_accel = 10.0;             // [rad/s^2] gimbal acceleration limit
  double angle_quantization = 0.0;     // [rad] angle sensor LSB; 0 = none
  double angle_noise_sigma = 0.0;      // [rad] angle sensor noise
  uint64_t seed = 1;
  Health health = Health::kNominal;
  double failure_rate_bias = 0.0;      // [rad/s] added to every gimbal rate when BIASED
  double failure_noise_factor = 10.0;
};

class CmgCluster {
 public:
  explicit CmgCluster(const CmgConfig& config);
  CommandResult Command(const std::vector<double>& gimbal_rate_cmd);
  // Gimbal rates [rad/s] held over [t, t + dt).
  const std::vector<double>& Output(double dt);
  // Measured gimbal angles from the true ones.
  std::vector<double> MeasureAngles(const std::vector<double>& true_angles);
  CommandResult SetHealth(Health h) { return ChangeHealth(&config_.health, h); }
  Health health() const { return config_.health; }
  const std::vector<double>& rates() const { return rate_; }
  const std::vector<double>& command() const { return cmd_; }
  const CmgConfig& config() const { return config_; }

 private:
  CmgConfig config_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::vector<double> cmd_, rate_;
};

}  // namespace satsim::devices
