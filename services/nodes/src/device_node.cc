#include "device_node.h"

namespace satsim::nodes {

const runtime::PortTable& DevicePorts() {
  static const runtime::PortTable table = {
      runtime::InPort<msg::DeviceFailureCommand>("failure", topics::kDeviceFailure, runtime::QosKind::kCommand),
      runtime::OutPort<msg::DeviceFailureStatus>("failure_status", topics::kDeviceFailureStatus, runtime::QosKind::kCommand),
  };
  return table;
}

using namespace satsim::runtime;

msg::DeviceHealth HealthToMsg(devices::Health h) { return static_cast<msg::DeviceHealth>(static_cast<int>(h)); }
devices::Health HealthFromMsg(msg::DeviceHealth h) { return static_cast<devices::Health>(static_cast<int>(h)); }

std::vector<devices::FailureEvent> ReadFailureSchedule(ConfigReader& r, devices::Health* initial) {
  devices::ParseHealth(r.Choice("health", devices::HealthNames(), "nominal"), initial);
  std::vector<devices::FailureEvent> out;
  if (!r.Has("failures")) return out;
  for (ConfigReader& f : r.Sequence("failures")) {
    devices::FailureEvent e;
    e.at_s = f.Number("at_s", 0.0, 1e10);
    devices::ParseHealth(f.Choice("health", devices::HealthNames(), "nominal"), &e.health);
    f.Finish();
    if (!out.empty() && e.at_s < out.back().at_s) f.Fail("at_s", "must not be earlier than the previous failure's");
    out.push_back(e);
  }
  return out;
}

int64_t PeriodFromRate(ConfigReader& r, double fallback_hz) {
  return static_cast<int64_t>(std::llround(1e9 / r.Number("rate_hz", 1e-4, 1000.0, fallback_hz)));
}

void DeviceNode::ApplyFailures(const StepContext& ctx, const SetHealthFn& set_health) {
  while (next_failure_ < schedule_.size() && schedule_[next_failure_].at_s * 1e9 <= ctx.t_ns + 0.5) {
    const devices::Health h = schedule_[next_failure_++].health;
    Report(h, set_health(h));
  }
  for (const auto& c : failure_cmd_->samples()) {
    if (c.device().to_string() != name()) continue;
    const devices::Health h = HealthFromMsg(c.health());
    Report(h, set_health(h));
  }
}

void DeviceNode::Report(devices::Health h, const devices::CommandResult& r) {
  if (r.accepted) {
    health_now_ = h;
    ++health_changes_;
    spdlog::warn("{}: health now {}", name(), devices::HealthName(h));
  } else {
    spdlog::error("{}: health change to {} refused: {}", name(), devices::HealthName(h), r.reason);
  }
  msg::DeviceFailureStatus s;
  s.device(name());
  s.health(HealthToMsg(health_now_));
  s.accepted(r.accepted);
  s.reason(r.reason.substr(0, 127));
  failure_status_->Write(s);
}

void DeviceNode::CountCommand(const devices::CommandResult& r, const std::string& what) {
  if (r.accepted) {
    ++commands_accepted_;
    return;
  }
  ++commands_rejected_;
  spdlog::warn("{}: {} rejected: {}", name(), what, r.reason);
}

void DeviceNode::FinalizeCommon(nlohmann::json& m) const {
  m[metric_prefix_ + "_commands_accepted"] = commands_accepted_;
  m[metric_prefix_ + "_commands_rejected"] = commands_rejected_;
  m[metric_prefix_ + "_health_changes"] = health_changes_;
}

}  // namespace satsim::nodes
