#include "satsim/devices/cmg.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace satsim::devices {

CmgCluster::CmgCluster(const CmgConfig& config)
    : config_(config), rng_(config.seed), cmd_(config.count, 0.0), rate_(config.count, 0.0) {
  if (config.count < 1 || config.count > 8) throw std::invalid_argument("cmg count must be 1..8");
  if (!(config.max_rate > 0 && config.max_accel > 0)) throw std::invalid_argument("cmg rate and acceleration limits must be > 0");
}

CommandResult CmgCluster::Command(const std::vector<double>& u) {
  if (static_cast<int>(u.size()) != config_.count) {
    return CommandResult::Reject("gimbal_rate_cmd has " + std::to_string(u.size()) + " rates; the cluster has " +
                                 std::to_string(config_.count) + " units");
  }
  for (size_t i = 0; i < u.size(); ++i) {
    if (!std::isfinite(u[i])) return CommandResult::Reject("gimbal_rate_cmd[" + std::to_string(i) + "] is not finite");
    if (std::abs(u[i]) > config_.max_rate * (1 + 1e-12)) {
      return CommandResult::Reject("gimbal_rate_cmd[" + std::to_string(i) + "] = " + std::to_string(u[i]) +
                                   " rad/s exceeds the limit " + std::to_string(config_.max_rate) + " rad/s");
    }
  }
  if (config_.health == Health::kOff || config_.health == Health::kFailed) {
    return CommandResult::Reject(std::string("device is ") + HealthName(config_.health));
  }
  cmd_ = u;
  return CommandResult::Ok();
}

const std::vector<double>& CmgCluster::Output(double dt) {
  switch (config_.health) {
    case Health::kOff:
    case Health::kFailed:
      std::fill(rate_.begin(), rate_.end(), 0.0);
      std::fill(cmd_.begin(), cmd_.end(), 0.0);
      return rate_;
    case Health::kStuck:
      return rate_;
    default:
      break;
  }
  const double dmax = config_.max_accel * dt;
  for (int i = 0; i < config_.count; ++i) {
    double target = cmd_[i];
    if (config_.health == Health::kBiased) target += config_.failure_rate_bias;
    rate_[i] += std::clamp(target - rate_[i], -dmax, dmax);
  }
  return rate_;
}

std::vector<double> CmgCluster::MeasureAngles(const std::vector<double>& true_angles) {
  std::vector<double> out(true_angles.size());
  const double k = config_.health == Health::kNoisy ? config_.failure_noise_factor : 1.0;
  for (size_t i = 0; i < out.size(); ++i) {
    double a = true_angles[i] + k * config_.angle_noise_sigma * normal_(rng_);
    if (config_.angle_quantization > 0) a = std::round(a / config_.angle_quantization) * config_.angle_quantization;
    out[i] = a;
  }
  return out;
}

}  // namespace satsim::devices
