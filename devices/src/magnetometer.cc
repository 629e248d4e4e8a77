#include "satsim/devices/magnetometer.h"

#include <cmath>
#include <stdexcept>

namespace satsim::devices {

Magnetometer::Magnetometer(const MagnetometerConfig& config) : config_(config), rng_(config.seed) {
  if (!(config.rate_hz > 0)) throw std::invalid_argument("magnetometer rate_hz must be > 0");
  if (!(config.noise_sigma >= 0)) throw std::invalid_argument("magnetometer noise_sigma must be >= 0");
  if (!(config.range > 0)) throw std::invalid_argument("magnetometer range must be > 0");
  const Eigen::Vector3d& a = config.misalignment;
  Eigen::Matrix3d skew;
  skew << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  distortion_ = (Eigen::Matrix3d::Identity() + Eigen::Matrix3d(config.scale_factor.asDiagonal())) *
                (Eigen::Matrix3d::Identity() + skew);
}

MagnetometerSample Magnetometer::Measure(const Eigen::Vector3d& b_true_B) {
  // Always draw the noise, whatever the health: the random stream then does not depend on failures.
  Eigen::Vector3d n(normal_(rng_), normal_(rng_), normal_(rng_));
  switch (config_.health) {
    case Health::kOff:
    case Health::kFailed:
      return {};
    case Health::kStuck:
      return last_;
    default:
      break;
  }
  double sigma = config_.noise_sigma;
  if (config_.health == Health::kNoisy) sigma *= config_.failure_noise_factor;
  Eigen::Vector3d b = distortion_ * b_true_B + config_.bias_B + sigma * n;
  if (config_.health == Health::kBiased) b += config_.failure_bias_B;
  MagnetometerSample out;
  out.valid = true;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(b[i]) > config_.range) {
      b[i] = std::copysign(config_.range, b[i]);
      out.valid = false;
    }
    if (config_.quantization > 0) b[i] = std::round(b[i] / config_.quantization) * config_.quantization;
  }
  out.b_meas_B = b;
  last_ = out;
  return out;
}

}  // namespace satsim::devices
