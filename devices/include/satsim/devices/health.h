// Device health and failure injection, common to every device model.
//
// Every model draws its random numbers whatever its health, so the random stream (and therefore every
// later sample) does not depend on when a failure was injected. Meaning of each health per device kind:
//   OFF     sensors: no sample (invalid); actuators: no output, commands rejected ("device is OFF")
//   STUCK   sensors: the last sample repeated; actuators: the output frozen at its value at failure,
//           commands still accepted (a real stuck unit does not say so: the FSW must notice)
//   BIASED  an extra bias (the failure bias of the config) added to the output
//   NOISY   the noise sigma multiplied by the failure factor
//   FAILED  like OFF, and it never recovers: later health changes are refused
#pragma once

#include <string>
#include <vector>

namespace satsim::devices {

enum class Health { kNominal, kOff, kStuck, kBiased, kNoisy, kFailed };

const char* HealthName(Health h);
// Parses "nominal", "off", "stuck", "biased", "noisy", "failed"; false for anything else.
bool ParseHealth(const std::string& name, Health* out);
const std::vector<std::string>& HealthNames();

// A change of health scheduled in the scenario (at sim time at_s) or sent by command.
struct FailureEvent {
  double at_s = 0;                    // [s] sim time
  Health health = Health::kNominal;
};

// The outcome of a command: accepted, or rejected with a reason naming the field and the limit.
struct CommandResult {
  bool accepted = true;
  std::string reason;
  static CommandResult Ok() { return {}; }
  static CommandResult Reject(std::string why) { return {false, std::move(why)}; }
};

// Applies a health change unless the device has FAILED for good. Returns the reason when refused.
CommandResult ChangeHealth(Health* current, Health next);

}  // namespace satsim::devices
