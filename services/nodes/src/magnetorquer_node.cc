// The emulated magnetorquers node (docs/hardware.md: its topics, rate, units and frames).
#include <cmath>
#include <stdexcept>

#include "device_node.h"
#include "device_kinds.h"
#include "satsim/astro/constants.h"
#include "satsim/devices/magnetorquer.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using Eigen::Vector3d;

namespace {

class MagnetorquerNode final : public DeviceNode {
 public:
  MagnetorquerNode(const NodeSpec& spec, const Scenario& sc) : DeviceNode(spec, sc) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = PeriodFromRate(r, 1.0);
    AsksFixedInterval();   // (Step returns t + period_ns_: docs/runtime.md "Completion implied by the data")
    c_.m_max = r.Number("max_dipole_Am2", 1e-6, 1e5, 50.0);
    c_.time_constant = r.Number("time_constant_s", 0.0, 1e3, 0.0);
    c_.power_at_max = r.Number("power_at_max_W", 0.0, 1e4, 5.0);
    c_.noise_sigma = r.Number("noise_sigma_Am2", 0.0, 1e4, 0.0);
    c_.failure_bias_B = r.Vector3("failure_bias_Am2", -1e5, 1e5, Vector3d::Zero());
    c_.failure_noise_factor = r.Number("failure_noise_factor", 1.0, 1e6, 10.0);
    c_.seed = static_cast<uint64_t>(r.Integer("seed", 0, INT64_MAX, 1));
    schedule_ = ReadFailureSchedule(r, &c_.health);
    r.Finish();
    model_ = std::make_unique<devices::Magnetorquers>(c_);
    cmd_ = &DeclareInput<msg::MagnetorquerCommand>(MagnetorquerPorts(), "cmd");
    act_ = &DeclareOutput<msg::MagnetorquerActuation>(MagnetorquerPorts(), "actuation");
    status_ = &DeclareOutput<msg::MagnetorquerStatus>(MagnetorquerPorts(), "status");
  }

  int64_t Step(const StepContext& ctx) override {
    ApplyFailures(ctx, [&](devices::Health h) { return model_->SetHealth(h); });
    ApplyCommands(*cmd_, "magnetorquer command", [&](const msg::MagnetorquerCommand& c) {
      return model_->Command(c.header().sim_time_ns() * 1e-9, Vector3d(c.m_cmd_B().data()), c.hold());
    });
    const Vector3d m = model_->Output(ctx.t(), period_ns_ * 1e-9);
    max_abs_ = std::max(max_abs_, m.cwiseAbs().maxCoeff());
    msg::MagnetorquerActuation a;
    for (int i = 0; i < 3; ++i) a.m_B()[i] = m[i];
    act_->Write(a);
    msg::MagnetorquerStatus s;
    for (int i = 0; i < 3; ++i) s.m_applied_B()[i] = m[i];
    s.power(model_->power());
    s.energy(model_->energy());
    StampLastCommand(s);
    s.health(HealthToMsg(model_->health()));
    status_->Write(s);
    return ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& m) override {
    FinalizeCommon(m);
    m["mtb_energy_J"] = model_->energy();
    m["mtb_dipole_impulse_Am2s"] = model_->dipole_impulse();
    m["max_abs_dipole_Am2"] = max_abs_;
  }

 private:
  devices::MagnetorquerConfig c_;
  std::unique_ptr<devices::Magnetorquers> model_;
  int64_t period_ns_;
  double max_abs_ = 0;
  Input<msg::MagnetorquerCommand>* cmd_;
  Output<msg::MagnetorquerActuation>* act_;
  Output<msg::MagnetorquerStatus>* status_;
};

}  // namespace

const runtime::PortTable& MagnetorquerPorts() {
  static const runtime::PortTable table = runtime::Join(DevicePorts(), {
      runtime::InPort<msg::MagnetorquerCommand>("cmd", topics::kMtbCommand, QosKind::kCommand),
      runtime::OutPort<msg::MagnetorquerActuation>("actuation", topics::kMtbActuation, QosKind::kData, OutputRate::kEveryStep),
      runtime::OutPort<msg::MagnetorquerStatus>("status", topics::kMtbStatus, QosKind::kData, OutputRate::kEveryStep),
  });
  return table;
}

std::unique_ptr<Node> MakeMagnetorquerNode(const NodeSpec& s, const Scenario& sc) { return std::make_unique<MagnetorquerNode>(s, sc); }

}  // namespace satsim::nodes
