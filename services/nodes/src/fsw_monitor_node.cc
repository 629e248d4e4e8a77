#include "fsw_monitor_node.h"

#include <cmath>

#include "satsim/fsw/field_monitor.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;

namespace {

class FswMonitorNode final : public Node {
 public:
  FswMonitorNode(const NodeSpec& spec, const Scenario& sc) : Node(spec.name, spec.spacecraft_id), monitor_({0.0}) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = static_cast<int64_t>(std::llround(r.Number("period_s", 1e-3, 86400.0, 1.0) * 1e9));
    AsksFixedInterval();   // (Step returns t + period_ns_: docs/runtime.md "Completion implied by the data")
    monitor_ = fsw::FieldMonitor({r.Number("filter_time_constant_s", 0.0, 1e4, 0.0)});
    r.Finish();
    mag_ = &DeclareInput<msg::MagnetometerMeasurement>(FswMonitorPorts(), "magnetometer");
    status_ = &DeclareOutput<msg::FswStatus>(FswMonitorPorts(), "status");
  }

  int64_t Step(const StepContext& ctx) override {
    for (const auto& m : mag_->samples()) {
      ++received_;
      if (!m.valid()) continue;
      monitor_.Update(m.header().sim_time_ns() * 1e-9, Eigen::Vector3d(m.b_meas_B()[0], m.b_meas_B()[1], m.b_meas_B()[2]));
    }
    msg::FswStatus s;
    s.mode(msg::FSW_MONITOR);
    s.measurements_received(received_);
    const Eigen::Vector3d w = monitor_.w_perp_B();
    for (int i = 0; i < 3; ++i) {
      s.b_est_B()[i] = monitor_.b_est_B()[i];
      s.b_dot_B()[i] = monitor_.b_dot_B()[i];
      s.w_est_B()[i] = w[i];
    }
    status_->Write(s);
    ++statuses_;
    last_w_perp_ = w.norm();
    return ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& metrics) override {
    metrics["fsw_measurements_received"] = received_;
    metrics["fsw_statuses_published"] = statuses_;
    metrics["fsw_final_w_perp_degps"] = last_w_perp_ * 180.0 / M_PI;
  }

 private:
  fsw::FieldMonitor monitor_;
  int64_t period_ns_ = 0;
  uint64_t received_ = 0, statuses_ = 0;
  double last_w_perp_ = 0;
  Input<msg::MagnetometerMeasurement>* mag_;
  Output<msg::FswStatus>* status_;
};

}  // namespace

const runtime::PortTable& FswMonitorPorts() {
  static const runtime::PortTable table = {
      runtime::InPort<msg::MagnetometerMeasurement>("magnetometer", topics::kMagnetometerMeas),
      runtime::OutPort<msg::FswStatus>("status", topics::kFswStatus, QosKind::kData, OutputRate::kEveryStep),
  };
  return table;
}

std::unique_ptr<Node> MakeFswMonitorNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<FswMonitorNode>(spec, scenario);
}

}  // namespace satsim::nodes
