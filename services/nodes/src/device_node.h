// Common parts of the device nodes: health conversions, the failure schedule from the scenario
// (`failures: [{at_s: 120, health: stuck}, ...]`), failure injection by command on satsim/dev/failure,
// and the report of every health change on satsim/dev/failure/status.
#pragma once

#include <spdlog/spdlog.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "satsim/devices/health.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/node.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

msg::DeviceHealth HealthToMsg(devices::Health h);
devices::Health HealthFromMsg(msg::DeviceHealth h);
// Reads `health` (initial) into *initial and `failures` (schedule), validating both.
std::vector<devices::FailureEvent> ReadFailureSchedule(runtime::ConfigReader& r, devices::Health* initial);
int64_t PeriodFromRate(runtime::ConfigReader& r, double fallback_hz);
// The ports every device kind has (failure in, failure_status out): the start of each device kind's table.
const runtime::PortTable& DevicePorts();

class DeviceNode : public runtime::Node {
 public:
  using SetHealthFn = std::function<devices::CommandResult(devices::Health)>;

 protected:
  DeviceNode(const runtime::NodeSpec& spec, const runtime::Scenario& sc)
      : Node(spec.name, spec.spacecraft_id),
        // (A fleet's node is named "<spacecraft>_<name>": its metrics keep the name its spacecraft gives it.)
        metric_prefix_(spec.spacecraft.empty() ? spec.name : spec.name.substr(spec.spacecraft.size() + 1)) {
    failure_cmd_ = &DeclareInput<msg::DeviceFailureCommand>(DevicePorts(), "failure");
    failure_status_ = &DeclareOutput<msg::DeviceFailureStatus>(DevicePorts(), "failure_status");
  }
  // Applies the schedule's changes due by ctx and the commands addressed to this node.
  void ApplyFailures(const runtime::StepContext& ctx, const SetHealthFn& set_health);
  // Each command of this step: refused if it is for another spacecraft, else `apply(command)`; the
  // outcome is counted, a refusal logged, and the last one kept for the status (StampLastCommand).
  template <class Cmd, class Apply>
  void ApplyCommands(const runtime::Input<Cmd>& in, const std::string& what, Apply&& apply) {
    for (const auto& c : in.samples()) {
      devices::CommandResult res = c.spacecraft_id() == spacecraft_id()
                                       ? apply(c)
                                       : devices::CommandResult::Reject("spacecraft_id = " + std::to_string(c.spacecraft_id()) +
                                                                        " is not this device's spacecraft (" +
                                                                        std::to_string(spacecraft_id()) + ")");
      CountCommand(res, what);
      last_command_ = res;
    }
  }
  template <class Status>
  void StampLastCommand(Status& s) const {
    s.last_command_accepted(last_command_.accepted);
    s.reject_reason(last_command_.reason.substr(0, 127));
  }
  // Logs a rejected command and counts it.
  void CountCommand(const devices::CommandResult& r, const std::string& what);
  void FinalizeCommon(nlohmann::json& m) const;
  std::string metric_prefix_;

  std::vector<devices::FailureEvent> schedule_;
  uint64_t commands_accepted_ = 0, commands_rejected_ = 0, health_changes_ = 0;

 private:
  void Report(devices::Health h, const devices::CommandResult& r);
  size_t next_failure_ = 0;
  devices::CommandResult last_command_;
  runtime::Input<msg::DeviceFailureCommand>* failure_cmd_;
  runtime::Output<msg::DeviceFailureStatus>* failure_status_;
  devices::Health health_now_ = devices::Health::kNominal;
};

}  // namespace satsim::nodes
