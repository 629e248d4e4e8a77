// The emulated attitude sensor node (docs/hardware.md: its topics, rate, units and frames).
#include <cmath>
#include <stdexcept>

#include "device_node.h"
#include "device_kinds.h"
#include "satsim/astro/constants.h"
#include "satsim/devices/attitude_sensor.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using Eigen::Vector3d;

namespace {

using constants::kDeg;

class AttitudeSensorNode final : public DeviceNode {
 public:
  AttitudeSensorNode(const NodeSpec& spec, const Scenario& sc) : DeviceNode(spec, sc) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = PeriodFromRate(r, 10.0);
    AsksFixedInterval();   // (Step returns t + period_ns_: docs/runtime.md "Completion implied by the data")
    c_.rate_hz = 1e9 / period_ns_;
    c_.attitude_sigma = r.Number("attitude_sigma_arcsec", 0.0, 1e5, 0.0) * kDeg / 3600.0;
    c_.rate_sigma = r.Number("rate_sigma_degps", 0.0, 10.0, 0.0) * kDeg;
    c_.rate_bias_B = r.Vector3("rate_bias_degps", -10.0, 10.0, Vector3d::Zero()) * kDeg;
    c_.failure_rate_bias_B = r.Vector3("failure_rate_bias_degps", -100.0, 100.0, Vector3d::Zero()) * kDeg;
    c_.failure_noise_factor = r.Number("failure_noise_factor", 1.0, 1e6, 10.0);
    c_.seed = static_cast<uint64_t>(r.Integer("seed", 0, INT64_MAX, 1));
    schedule_ = ReadFailureSchedule(r, &c_.health);
    device_id_ = static_cast<uint16_t>(r.Integer("device_id", 0, 65535, 0));
    r.Finish();
    model_ = std::make_unique<devices::AttitudeSensor>(c_);
    truth_ = &DeclareInput<msg::PlantTruth>(AttitudeSensorPorts(), "truth");
    out_ = &DeclareOutput<msg::AttitudeMeasurement>(AttitudeSensorPorts(), "meas");
  }

  int64_t Step(const StepContext& ctx) override {
    ApplyFailures(ctx, [&](devices::Health h) { return model_->SetHealth(h); });
    const msg::PlantTruth* t = truth_->latest();
    if (!t || t->header().sim_time_ns() != ctx.t_ns) throw std::runtime_error("no plant truth for this step");
    const devices::AttitudeSample s = model_->Measure(
        Eigen::Quaterniond(t->q_NB()[0], t->q_NB()[1], t->q_NB()[2], t->q_NB()[3]), Vector3d(t->w_NB_B().data()));
    msg::AttitudeMeasurement m;
    m.device_id(device_id_);
    m.q_NB() = {s.q_NB.w(), s.q_NB.x(), s.q_NB.y(), s.q_NB.z()};
    for (int i = 0; i < 3; ++i) m.w_NB_B()[i] = s.w_NB_B[i];
    m.valid(s.valid);
    m.health(HealthToMsg(model_->health()));
    out_->Write(m);
    ++samples_;
    return ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& m) override {
    FinalizeCommon(m);
    m["attitude_sensor_samples"] = samples_;
  }

 private:
  devices::AttitudeSensorConfig c_;
  std::unique_ptr<devices::AttitudeSensor> model_;
  int64_t period_ns_;
  bool every_step_ = false;
  uint16_t device_id_ = 0;
  uint64_t samples_ = 0;
  Input<msg::PlantTruth>* truth_;
  Output<msg::AttitudeMeasurement>* out_;
};

}  // namespace

const runtime::PortTable& AttitudeSensorPorts() {
  static const runtime::PortTable table = runtime::Join(DevicePorts(), {
      runtime::InPort<msg::PlantTruth>("truth", topics::kPlantTruth),
      runtime::OutPort<msg::AttitudeMeasurement>("meas", topics::kAttitudeMeas, QosKind::kData, OutputRate::kEveryStep),
  });
  return table;
}

std::unique_ptr<Node> MakeAttitudeSensorNode(const NodeSpec& s, const Scenario& sc) { return std::make_unique<AttitudeSensorNode>(s, sc); }

}  // namespace satsim::nodes
