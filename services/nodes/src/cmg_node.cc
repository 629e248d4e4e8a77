// The emulated CMGs node (docs/hardware.md: its topics, rate, units and frames).
#include <cmath>
#include <stdexcept>

#include "device_node.h"
#include "device_kinds.h"
#include "satsim/astro/constants.h"
#include "satsim/devices/cmg.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using Eigen::Vector3d;

namespace {

using constants::kDeg;

class CmgNode final : public DeviceNode {
 public:
  CmgNode(const NodeSpec& spec, const Scenario& sc) : DeviceNode(spec, sc) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = PeriodFromRate(r, 10.0);
    AsksFixedInterval();   // (Step returns t + period_ns_: docs/runtime.md "Completion implied by the data")
    c_.count = static_cast<int>(r.Integer("count", 1, 8, 4));
    c_.h0 = r.Number("h0_Nms", 0.0, 1e5);
    c_.max_rate = r.Number("max_rate_degps", 1e-3, 1e4, 60.0) * kDeg;
    c_.max_accel = r.Number("max_accel_degps2", 1e-3, 1e6, 600.0) * kDeg;
    c_.angle_quantization = r.Number("angle_quantization_deg", 0.0, 10.0, 0.0) * kDeg;
    c_.angle_noise_sigma = r.Number("angle_noise_sigma_deg", 0.0, 10.0, 0.0) * kDeg;
    c_.failure_rate_bias = r.Number("failure_rate_bias_degps", -1e3, 1e3, 0.0) * kDeg;
    c_.failure_noise_factor = r.Number("failure_noise_factor", 1.0, 1e6, 10.0);
    c_.seed = static_cast<uint64_t>(r.Integer("seed", 0, INT64_MAX, 1));
    schedule_ = ReadFailureSchedule(r, &c_.health);
    r.Finish();
    model_ = std::make_unique<devices::CmgCluster>(c_);
    cmd_ = &DeclareInput<msg::CmgCommand>(CmgPorts(), "cmd");
    truth_ = &DeclareInput<msg::PlantTruth>(CmgPorts(), "truth");
    act_ = &DeclareOutput<msg::CmgActuation>(CmgPorts(), "actuation");
    status_ = &DeclareOutput<msg::CmgStatus>(CmgPorts(), "status");
  }

  int64_t Step(const StepContext& ctx) override {
    ApplyFailures(ctx, [&](devices::Health h) { return model_->SetHealth(h); });
    ApplyCommands(*cmd_, "CMG command", [&](const msg::CmgCommand& c) {
      return model_->Command(std::vector<double>(c.gimbal_rate_cmd().begin(), c.gimbal_rate_cmd().end()));
    });
    const msg::PlantTruth* t = truth_->latest();
    if (!t || t->header().sim_time_ns() != ctx.t_ns) throw std::runtime_error("no plant truth for this step");
    if (static_cast<int>(t->gimbal_angle().size()) != c_.count) {
      throw std::runtime_error("the plant has " + std::to_string(t->gimbal_angle().size()) + " CMGs; this device has " +
                               std::to_string(c_.count));
    }
    const auto& rates = model_->Output(period_ns_ * 1e-9);
    for (double u : rates) max_rate_ = std::max(max_rate_, std::abs(u));
    msg::CmgActuation a;
    a.gimbal_rate(std::vector<double>(rates.begin(), rates.end()));
    act_->Write(a);
    msg::CmgStatus s;
    s.gimbal_angle_meas(model_->MeasureAngles(std::vector<double>(t->gimbal_angle().begin(), t->gimbal_angle().end())));
    s.gimbal_rate(std::vector<double>(rates.begin(), rates.end()));
    s.h0(c_.h0);
    StampLastCommand(s);
    s.health(HealthToMsg(model_->health()));
    status_->Write(s);
    return ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& m) override {
    FinalizeCommon(m);
    m["cmg_max_gimbal_rate_degps"] = max_rate_ / kDeg;
  }

 private:
  devices::CmgConfig c_;
  std::unique_ptr<devices::CmgCluster> model_;
  int64_t period_ns_;
  double max_rate_ = 0;
  Input<msg::CmgCommand>* cmd_;
  Input<msg::PlantTruth>* truth_;
  Output<msg::CmgActuation>* act_;
  Output<msg::CmgStatus>* status_;
};

}  // namespace

const runtime::PortTable& CmgPorts() {
  static const runtime::PortTable table = runtime::Join(DevicePorts(), {
      runtime::InPort<msg::CmgCommand>("cmd", topics::kCmgCommand, QosKind::kCommand),
      runtime::InPort<msg::PlantTruth>("truth", topics::kPlantTruth),
      runtime::OutPort<msg::CmgActuation>("actuation", topics::kCmgActuation, QosKind::kData, OutputRate::kEveryStep),
      runtime::OutPort<msg::CmgStatus>("status", topics::kCmgStatus, QosKind::kData, OutputRate::kEveryStep),
  });
  return table;
}

std::unique_ptr<Node> MakeCmgNode(const NodeSpec& s, const Scenario& sc) { return std::make_unique<CmgNode>(s, sc); }

}  // namespace satsim::nodes
