#include "satsim/devices/solar_array_drive.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace satsim::devices {

SolarArrayDrive::SolarArrayDrive(const SadConfig& config) : config_(config) {
  if (!(config.step_angle > 0 && config.step_rate > 0)) throw std::invalid_argument("sad step angle and rate must be > 0");
  if (!(config.min_angle < config.max_angle)) throw std::invalid_argument("sad min_angle must be < max_angle");
  steps_ = std::llround(config.initial_angle / config.step_angle);
  target_steps_ = steps_;
}

bool SolarArrayDrive::halted() const {
  return config_.health == Health::kOff || config_.health == Health::kFailed || config_.health == Health::kStuck;
}

double SolarArrayDrive::angle_meas() const {
  int64_t s = steps_;
  if (config_.health == Health::kBiased) s += config_.failure_step_offset;
  return s * config_.step_angle;
}

CommandResult SolarArrayDrive::Command(SadMode mode, double angle_cmd) {
  if (mode == SadMode::kGoto) {
    if (!std::isfinite(angle_cmd)) return CommandResult::Reject("angle_cmd is not finite");
    if (angle_cmd < config_.min_angle || angle_cmd > config_.max_angle) {
      return CommandResult::Reject("angle_cmd = " + std::to_string(angle_cmd) + " rad is outside [" +
                                   std::to_string(config_.min_angle) + ", " + std::to_string(config_.max_angle) + "] rad");
    }
  }
  if (config_.health == Health::kOff || config_.health == Health::kFailed) {
    return CommandResult::Reject(std::string("device is ") + HealthName(config_.health));
  }
  mode_ = mode;
  if (mode == SadMode::kGoto) target_steps_ = std::llround(angle_cmd / config_.step_angle);
  if (mode == SadMode::kPark) target_steps_ = std::llround(config_.park_angle / config_.step_angle);
  if (mode == SadMode::kHold) target_steps_ = steps_;
  return CommandResult::Ok();
}

double SolarArrayDrive::Output(double dt) {
  rate_ = 0;
  if (halted() || dt <= 0) {
    step_budget_ = 0;
    return 0;
  }
  const int64_t remaining = target_steps_ - steps_;
  if (remaining == 0) {
    step_budget_ = 0;
    return 0;
  }
  step_budget_ += config_.step_rate * dt;
  const int64_t can = static_cast<int64_t>(std::floor(step_budget_ + 1e-9));
  const int64_t n = std::min<int64_t>(can, std::llabs(remaining));
  step_budget_ -= static_cast<double>(n);
  const int64_t signed_n = remaining > 0 ? n : -n;
  steps_ += signed_n;
  if (steps_ == target_steps_) step_budget_ = 0;
  rate_ = signed_n * config_.step_angle / dt;
  return rate_;
}

}  // namespace satsim::devices
