// GNSS navigation receiver with attitude (paper 000): every period it reports the position and
// velocity in the Earth-fixed frame E and the attitude quaternion of the body relative to E, each
// with white noise:
//   p_meas = p_EB_E + n_p,  v_meas = v_EB_E + n_v,  q_meas = q_EB * exp(n_q / 2)   (n_q a small body-axis rotation)
// Outages (sim-time intervals) and the failure modes of health.h make a fix invalid.
// BIASED adds failure_position_bias_E to the position.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <vector>

#include "satsim/devices/health.h"

namespace satsim::devices {

struct GnssOutage {
  double start_s = 0, end_s = 0;       // [s] sim time: no valid fix in [start, end)
};

struct GnssConfig {
  double rate_hz = 1.0;                // [Hz] fix rate (paper 000: T_p = 1 s)
  double position_sigma = 0.0;         // [m] per axis, 1 sigma
  double velocity_sigma = 0.0;         // [m/s] per axis
  double attitude_sigma = 0.0;         // [rad] per body axis
  std::vector<GnssOutage> outages;
  uint64_t seed = 1;
  Health health = Health::kNominal;
  Eigen::Vector3d failure_position_bias_E = Eigen::Vector3d::Zero();   // [m] when BIASED
  double failure_noise_factor = 10.0;  // [-] sigma multiplier when NOISY
};

struct GnssTruth {
  Eigen::Vector3d p_EB_E = Eigen::Vector3d::Zero();   // [m]
  Eigen::Vector3d v_EB_E = Eigen::Vector3d::Zero();   // [m/s] relative to E
  Eigen::Quaterniond q_EB = Eigen::Quaterniond::Identity();
  // From inertial truth and the sidereal angle (E rotates about N's z at earth_rate).
  static GnssTruth FromInertial(const Eigen::Vector3d& p_NB_N, const Eigen::Vector3d& v_NB_N,
                                const Eigen::Quaterniond& q_NB, double gmst, double earth_rate);
};

struct GnssFix {
  Eigen::Vector3d p_EB_E = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_EB_E = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_EB = Eigen::Quaterniond::Identity();
  bool valid = false;
};

class GnssReceiver {
 public:
  explicit GnssReceiver(const GnssConfig& config);
  GnssFix Measure(double t, const GnssTruth& truth);
  CommandResult SetHealth(Health h) { return ChangeHealth(&config_.health, h); }
  Health health() const { return config_.health; }
  const GnssConfig& config() const { return config_; }

 private:
  GnssConfig config_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  GnssFix last_;
};

}  // namespace satsim::devices
