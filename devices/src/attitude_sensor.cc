#include "satsim/devices/attitude_sensor.h"

#include <stdexcept>

namespace satsim::devices {

AttitudeSensor::AttitudeSensor(const AttitudeSensorConfig& c) : c_(c), rng_(c.seed) {
  if (!(c.rate_hz > 0 && c.attitude_sigma >= 0 && c.rate_sigma >= 0)) {
    throw std::invalid_argument("attitude sensor: rate_hz > 0 and sigmas >= 0");
  }
}

AttitudeSample AttitudeSensor::Measure(const Eigen::Quaterniond& q_NB, const Eigen::Vector3d& w_NB_B) {
  Eigen::Matrix<double, 6, 1> n;
  for (int i = 0; i < 6; ++i) n[i] = n_(rng_);
  if (c_.health == Health::kOff || c_.health == Health::kFailed) return {};
  if (c_.health == Health::kStuck) return last_;
  const double k = c_.health == Health::kNoisy ? c_.failure_noise_factor : 1.0;
  const Eigen::Vector3d d = k * c_.attitude_sigma * n.head<3>();
  AttitudeSample s;
  s.q_NB = d.norm() > 0 ? (q_NB * Eigen::Quaterniond(Eigen::AngleAxisd(d.norm(), d.normalized()))).normalized() : q_NB;
  s.w_NB_B = w_NB_B + c_.rate_bias_B + k * c_.rate_sigma * n.tail<3>();
  if (c_.health == Health::kBiased) s.w_NB_B += c_.failure_rate_bias_B;
  s.valid = true;
  last_ = s;
  return s;
}

}  // namespace satsim::devices
