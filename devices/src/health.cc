#include "satsim/devices/health.h"

namespace satsim::devices {

const std::vector<std::string>& HealthNames() {
  static const std::vector<std::string> names = {"nominal", "off", "stuck", "biased", "noisy", "failed"};
  return names;
}

const char* HealthName(Health h) { return HealthNames()[static_cast<int>(h)].c_str(); }

bool ParseHealth(const std::string& name, Health* out) {
  const auto& names = HealthNames();
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) {
      *out = static_cast<Health>(i);
      return true;
    }
  }
  return false;
}

CommandResult ChangeHealth(Health* current, Health next) {
  if (*current == Health::kFailed && next != Health::kFailed) {
    return CommandResult::Reject(std::string("health = ") + HealthName(next) +
                                 " refused: the device has FAILED and does not recover");
  }
  *current = next;
  return CommandResult::Ok();
}

}  // namespace satsim::devices
