// Attitude sensor: a star tracker (attitude q_NB with a small random rotation of sigma per body axis)
// and a rate gyro (w_NB_B + bias + white noise), sampled together. BIASED adds failure_rate_bias to the
// gyro; STUCK repeats the last sample; OFF/FAILED give no valid sample; NOISY multiplies both sigmas.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cstdint>
#include <random>

#include "satsim/devices/health.h"

namespace satsim::devices {

struct AttitudeSensorConfig {
  double rate_hz = 10.0;
  double attitude_sigma = 0.0;          // [rad] star tracker, per axis
  double rate_sigma = 0.0;              // [rad/s] gyro white noise per axis
  Eigen::Vector3d rate_bias_B = Eigen::Vector3d::Zero();   // [rad/s]
  uint64_t seed = 1;
  Health health = Health::kNominal;
  Eigen::Vector3d failure_rate_bias_B = Eigen::Vector3d::Zero();
  double failure_noise_factor = 10.0;
};

struct AttitudeSample {
  Eigen::Quaterniond q_NB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d w_NB_B = Eigen::Vector3d::Zero();
  bool valid = false;
};

class AttitudeSensor {
 public:
  explicit AttitudeSensor(const AttitudeSensorConfig& c);
  AttitudeSample Measure(const Eigen::Quaterniond& q_NB, const Eigen::Vector3d& w_NB_B);
  CommandResult SetHealth(Health h) { return ChangeHealth(&c_.health, h); }
  Health health() const { return c_.health; }

 private:
  AttitudeSensorConfig c_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_{0.0, 1.0};
  AttitudeSample last_;
};

}  // namespace satsim::devices
