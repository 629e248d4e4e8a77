#include "satsim/devices/thruster.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace satsim::devices {

Thruster::Thruster(const ThrusterConfig& config)
    : config_(config), close_at_(std::numeric_limits<double>::infinity()), propellant_(config.propellant_mass) {
  if (!(config.thrust >= 0 && config.isp > 0)) throw std::invalid_argument("thruster thrust must be >= 0 and isp > 0");
  if (!(config.min_on_time >= 0 && config.propellant_mass >= 0)) throw std::invalid_argument("thruster min_on_time and propellant must be >= 0");
  if (!(config.u_thrust_B.norm() > 0)) throw std::invalid_argument("thruster direction must be non-zero");
  config_.u_thrust_B.normalize();
}

CommandResult Thruster::Command(double t, bool fire, double duration) {
  if (!(duration >= 0 && std::isfinite(duration))) {
    return CommandResult::Reject("duration = " + std::to_string(duration) + " s: must be finite and >= 0");
  }
  if (config_.health == Health::kOff || config_.health == Health::kFailed) {
    return CommandResult::Reject(std::string("device is ") + HealthName(config_.health));
  }
  if (fire) {
    if (propellant_ <= 0) return CommandResult::Reject("propellant empty (0 kg left): fire refused");
    close_pending_ = false;
    if (!open_ && config_.health != Health::kStuck) {
      open_ = true;
      opened_at_ = t;
    }
    close_at_ = duration > 0 ? t + std::max(duration, config_.min_on_time) : std::numeric_limits<double>::infinity();
    return CommandResult::Ok();
  }
  if (open_ && config_.health != Health::kStuck) {
    if (t - opened_at_ >= config_.min_on_time - 1e-9) {
      open_ = false;
    } else {
      close_pending_ = true;
    }
  }
  return CommandResult::Ok();
}

CommandResult Thruster::SetHealth(Health h) {
  CommandResult r = ChangeHealth(&config_.health, h);
  if (r.accepted && (h == Health::kOff || h == Health::kFailed)) open_ = close_pending_ = false;
  return r;
}

double Thruster::NextChange(double t) const {
  if (!open_) return std::numeric_limits<double>::infinity();
  double next = t + propellant_ / mass_flow_now();
  if (close_pending_) next = std::min(next, opened_at_ + config_.min_on_time);
  return std::min(next, close_at_);
}

void Thruster::Settle(double t) {
  if (!open_ || config_.health == Health::kStuck) return;
  if ((close_pending_ && t - opened_at_ >= config_.min_on_time - 1e-9) || t >= close_at_ - 1e-9) {
    open_ = close_pending_ = false;
  }
}

double Thruster::thrust_now() const {
  if (!open_) return 0.0;
  return config_.thrust * (config_.health == Health::kBiased ? config_.failure_thrust_factor : 1.0);
}

double Thruster::mass_flow_now() const {
  return open_ ? mass_flow_open() * (config_.health == Health::kBiased ? config_.failure_thrust_factor : 1.0) : 0.0;
}

ThrusterOutput Thruster::Output(double t, double dt) {
  Settle(t);
  ThrusterOutput out;
  if (!open_ || dt <= 0) return out;
  const double factor = config_.health == Health::kBiased ? config_.failure_thrust_factor : 1.0;
  const double flow = mass_flow_open() * factor;
  double burn = dt;
  if (flow * dt >= propellant_) {
    burn = flow > 0 ? propellant_ / flow : dt;
    open_ = false;   // runs dry inside the interval
  }
  out.thrust = config_.thrust * factor * burn / dt;
  out.mass_flow = flow * burn / dt;
  propellant_ = std::max(0.0, propellant_ - flow * burn);
  on_time_ += burn;
  impulse_ += config_.thrust * factor * burn;
  return out;
}

}  // namespace satsim::devices
