// Three-axis magnetometer model: turns the true field in body axes into what the unit reports.
//   b_meas = Q( sat( (I + diag(scale)) (I + [misalignment]x) b_true + bias + n ) ),  n ~ N(0, sigma^2 I)
// with Q the quantization to `quantization` [T] and sat the +-range clip (a clipped axis makes the
// sample invalid). Failure modes: OFF (invalid, zero), STUCK (last output repeated), BIASED (extra
// bias), NOISY (sigma multiplied). The random stream is local and seeded: a run is repeatable.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <random>

#include "satsim/devices/health.h"

namespace satsim::devices {

struct MagnetometerConfig {
  double rate_hz = 1.0;                    // [Hz] sample rate
  double noise_sigma = 0.0;                // [T] white noise per axis (1 sigma)
  Eigen::Vector3d bias_B = Eigen::Vector3d::Zero();         // [T]
  Eigen::Vector3d scale_factor = Eigen::Vector3d::Zero();   // [-] per-axis scale-factor error
  Eigen::Vector3d misalignment = Eigen::Vector3d::Zero();   // [rad] small rotation of the sensor axes
  double quantization = 0.0;               // [T] LSB; 0 = none
  double range = 1e-4;                     // [T] per-axis full scale
  uint64_t seed = 1;
  Health health = Health::kNominal;
  Eigen::Vector3d failure_bias_B = Eigen::Vector3d::Zero();  // [T] extra bias when BIASED
  double failure_noise_factor = 10.0;      // [-] sigma multiplier when NOISY
};

struct MagnetometerSample {
  Eigen::Vector3d b_meas_B = Eigen::Vector3d::Zero();   // [T]
  bool valid = false;
};

class Magnetometer {
 public:
  explicit Magnetometer(const MagnetometerConfig& config);
  MagnetometerSample Measure(const Eigen::Vector3d& b_true_B);
  CommandResult SetHealth(Health h) { return ChangeHealth(&config_.health, h); }
  Health health() const { return config_.health; }
  const MagnetometerConfig& config() const { return config_; }

 private:
  MagnetometerConfig config_;
  Eigen::Matrix3d distortion_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  MagnetometerSample last_;
};

}  // namespace satsim::devices
