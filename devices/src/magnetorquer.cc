#include "satsim/devices/magnetorquer.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace satsim::devices {

Magnetorquers::Magnetorquers(const MagnetorquerConfig& config) : config_(config), rng_(config.seed) {
  if (!(config.m_max > 0)) throw std::invalid_argument("magnetorquer m_max must be > 0");
  if (!(config.time_constant >= 0)) throw std::invalid_argument("magnetorquer time_constant must be >= 0");
}

CommandResult Magnetorquers::Command(double t, const Eigen::Vector3d& m_cmd_B, double hold) {
  if (!m_cmd_B.allFinite()) return CommandResult::Reject("m_cmd_B is not finite");
  if (!std::isfinite(hold) || hold < 0) return CommandResult::Reject("hold = " + std::to_string(hold) + " s must be >= 0");
  if (config_.health == Health::kOff || config_.health == Health::kFailed) {
    return CommandResult::Reject(std::string("device is ") + HealthName(config_.health));
  }
  target_ = m_cmd_B.cwiseMax(-config_.m_max).cwiseMin(config_.m_max);
  hold_until_ = hold > 0 ? t + hold : -1;
  return CommandResult::Ok();
}

CommandResult Magnetorquers::SetHealth(Health h) {
  const bool was_stuck = config_.health == Health::kStuck;
  CommandResult r = ChangeHealth(&config_.health, h);
  if (r.accepted && was_stuck && h != Health::kStuck) state_ = applied_;
  return r;
}

Eigen::Vector3d Magnetorquers::Output(double t, double dt) {
  const Eigen::Vector3d n(normal_(rng_), normal_(rng_), normal_(rng_));
  if (hold_until_ >= 0 && t >= hold_until_ - 1e-9) {
    target_.setZero();
    hold_until_ = -1;
  }
  Eigen::Vector3d mean;
  switch (config_.health) {
    case Health::kOff:
    case Health::kFailed:
      target_.setZero();
      state_.setZero();
      mean.setZero();
      break;
    case Health::kStuck:
      mean = applied_;
      break;
    default: {
      const double tau = config_.time_constant;
      if (tau > 0 && dt > 0) {
        const double decay = std::exp(-dt / tau);
        mean = target_ + (state_ - target_) * (tau / dt) * (1.0 - decay);
        state_ = target_ + (state_ - target_) * decay;
      } else {
        mean = target_;
        state_ = target_;
      }
      double sigma = config_.noise_sigma;
      if (config_.health == Health::kNoisy) sigma *= config_.failure_noise_factor;
      mean += sigma * n;
      if (config_.health == Health::kBiased) mean += config_.failure_bias_B;
      mean = mean.cwiseMax(-config_.m_max).cwiseMin(config_.m_max);
    }
  }
  applied_ = mean;
  power_ = config_.power_at_max * (mean / config_.m_max).squaredNorm();
  energy_ += power_ * dt;
  impulse_ += mean.norm() * dt;
  return mean;
}

}  // namespace satsim::devices
