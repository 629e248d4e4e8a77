// The emulated solar-array drive node (docs/hardware.md: its topics, rate, units and frames).
#include <cmath>
#include <stdexcept>

#include "device_node.h"
#include "device_kinds.h"
#include "satsim/astro/constants.h"
#include "satsim/devices/solar_array_drive.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using Eigen::Vector3d;

namespace {

using constants::kDeg;

class SolarArrayDriveNode final : public DeviceNode {
 public:
  SolarArrayDriveNode(const NodeSpec& spec, const Scenario& sc) : DeviceNode(spec, sc) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = PeriodFromRate(r, 1.0);
    AsksFixedInterval();   // (Step returns t + period_ns_: docs/runtime.md "Completion implied by the data")
    c_.step_angle = r.Number("step_angle_deg", 1e-5, 90.0, 0.1) * kDeg;
    c_.step_rate = r.Number("step_rate_hz", 1e-3, 1e5, 10.0);
    c_.park_angle = r.Number("park_angle_deg", -180.0, 180.0, 0.0) * kDeg;
    c_.min_angle = r.Number("min_angle_deg", -360.0, 360.0, -180.0) * kDeg;
    c_.max_angle = r.Number("max_angle_deg", -360.0, 360.0, 180.0) * kDeg;
    c_.initial_angle = r.Number("initial_angle_deg", -360.0, 360.0, 0.0) * kDeg;
    c_.failure_step_offset = r.Integer("failure_step_offset", -1000000, 1000000, 0);
    if (!(c_.min_angle < c_.max_angle)) r.Fail("max_angle_deg", "must be greater than min_angle_deg");
    schedule_ = ReadFailureSchedule(r, &c_.health);
    r.Finish();
    model_ = std::make_unique<devices::SolarArrayDrive>(c_);
    cmd_ = &DeclareInput<msg::SolarArrayCommand>(SolarArrayDrivePorts(), "cmd");
    act_ = &DeclareOutput<msg::SolarArrayActuation>(SolarArrayDrivePorts(), "actuation");
    status_ = &DeclareOutput<msg::SolarArrayStatus>(SolarArrayDrivePorts(), "status");
  }

  int64_t Step(const StepContext& ctx) override {
    ApplyFailures(ctx, [&](devices::Health h) { return model_->SetHealth(h); });
    ApplyCommands(*cmd_, "solar-array command", [&](const msg::SolarArrayCommand& c) {
      const devices::SadMode mode = c.mode() == msg::SAD_GOTO ? devices::SadMode::kGoto
                                    : c.mode() == msg::SAD_PARK ? devices::SadMode::kPark
                                                                : devices::SadMode::kHold;
      return model_->Command(mode, c.angle_cmd());
    });
    const double rate = model_->Output(period_ns_ * 1e-9);
    msg::SolarArrayActuation a;
    a.panel_rate(rate);
    a.panel_accel(0.0);
    act_->Write(a);
    msg::SolarArrayStatus s;
    s.angle_meas(model_->angle_meas());
    s.rate(rate);
    s.step_count(model_->step_count());
    s.moving(model_->moving());
    StampLastCommand(s);
    s.health(HealthToMsg(model_->health()));
    status_->Write(s);
    return ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& m) override {
    FinalizeCommon(m);
    m["sad_final_angle_deg"] = model_->angle() / kDeg;
  }

 private:
  devices::SadConfig c_;
  std::unique_ptr<devices::SolarArrayDrive> model_;
  int64_t period_ns_;
  Input<msg::SolarArrayCommand>* cmd_;
  Output<msg::SolarArrayActuation>* act_;
  Output<msg::SolarArrayStatus>* status_;
};

}  // namespace

const runtime::PortTable& SolarArrayDrivePorts() {
  static const runtime::PortTable table = runtime::Join(DevicePorts(), {
      runtime::InPort<msg::SolarArrayCommand>("cmd", topics::kSadCommand, QosKind::kCommand),
      runtime::OutPort<msg::SolarArrayActuation>("actuation", topics::kSadActuation, QosKind::kData, OutputRate::kEveryStep),
      runtime::OutPort<msg::SolarArrayStatus>("status", topics::kSadStatus, QosKind::kData, OutputRate::kEveryStep),
  });
  return table;
}

std::unique_ptr<Node> MakeSolarArrayDriveNode(const NodeSpec& s, const Scenario& sc) { return std::make_unique<SolarArrayDriveNode>(s, sc); }

}  // namespace satsim::nodes
