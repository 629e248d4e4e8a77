#include "magnetometer_node.h"

#include <cmath>

#include "device_node.h"
#include "satsim/devices/magnetometer.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;

namespace {

devices::MagnetometerConfig ReadConfig(ConfigReader& r) {
  devices::MagnetometerConfig c;
  c.rate_hz = r.Number("rate_hz", 1e-3, 1000.0, 1.0);
  c.noise_sigma = r.Number("noise_sigma_nT", 0.0, 1e6, 0.0) * 1e-9;
  c.bias_B = r.Vector3("bias_nT", -1e6, 1e6, Eigen::Vector3d::Zero()) * 1e-9;
  c.scale_factor = r.Vector3("scale_factor", -0.5, 0.5, Eigen::Vector3d::Zero());
  c.misalignment = r.Vector3("misalignment_deg", -10.0, 10.0, Eigen::Vector3d::Zero()) * M_PI / 180.0;
  c.quantization = r.Number("quantization_nT", 0.0, 1e5, 0.0) * 1e-9;
  c.range = r.Number("range_nT", 1.0, 1e7, 100000.0) * 1e-9;
  c.seed = static_cast<uint64_t>(r.Integer("seed", 0, INT64_MAX, 1));
  c.failure_bias_B = r.Vector3("failure_bias_nT", -1e6, 1e6, Eigen::Vector3d::Zero()) * 1e-9;
  c.failure_noise_factor = r.Number("failure_noise_factor", 1.0, 1e6, 10.0);
  return c;
}

class MagnetometerNode final : public DeviceNode {
 public:
  MagnetometerNode(const NodeSpec& spec, const Scenario& sc) : DeviceNode(spec, sc) {
    ConfigReader r = NodeConfig(spec, sc);
    config_ = ReadConfig(r);
    device_id_ = static_cast<uint16_t>(r.Integer("device_id", 0, 65535, 0));
    schedule_ = ReadFailureSchedule(r, &config_.health);
    r.Finish();
    model_ = std::make_unique<devices::Magnetometer>(config_);
    period_ns_ = static_cast<int64_t>(std::llround(1e9 / config_.rate_hz));
    AsksFixedInterval();   // (Step returns t + period_ns_: docs/runtime.md "Completion implied by the data")
    env_ = &DeclareInput<msg::Environment>(MagnetometerPorts(), "environment");
    out_ = &DeclareOutput<msg::MagnetometerMeasurement>(MagnetometerPorts(), "meas");
  }

  int64_t Step(const StepContext& ctx) override {
    ApplyFailures(ctx, [&](devices::Health h) { return model_->SetHealth(h); });
    // The environment at this step (the plant runs first); otherwise the latest one.
    const msg::Environment* env = env_->latest();
    if (!env) throw std::runtime_error("no environment sample from the plant yet");
    if (env->header().sim_time_ns() != ctx.t_ns) {
      throw std::runtime_error("environment sample is for t=" + std::to_string(env->header().sim_time_ns()) +
                               " ns, not for this step");
    }
    const Eigen::Vector3d b_B(env->b_B()[0], env->b_B()[1], env->b_B()[2]);
    const devices::MagnetometerSample s = model_->Measure(b_B);
    msg::MagnetometerMeasurement m;
    m.device_id(device_id_);
    for (int i = 0; i < 3; ++i) m.b_meas_B()[i] = s.b_meas_B[i];
    m.valid(s.valid);
    m.health(HealthToMsg(model_->health()));
    out_->Write(m);
    ++samples_;
    if (!s.valid) ++invalid_;
    return ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& metrics) override {
    FinalizeCommon(metrics);
    metrics["magnetometer_samples"] = samples_;
    metrics["magnetometer_invalid_samples"] = invalid_;
  }

 private:
  devices::MagnetometerConfig config_;
  std::unique_ptr<devices::Magnetometer> model_;
  uint16_t device_id_ = 0;
  int64_t period_ns_ = 0;
  uint64_t samples_ = 0, invalid_ = 0;
  Input<msg::Environment>* env_;
  Output<msg::MagnetometerMeasurement>* out_;
};

}  // namespace

const runtime::PortTable& MagnetometerPorts() {
  static const runtime::PortTable table = runtime::Join(DevicePorts(), {
      runtime::InPort<msg::Environment>("environment", topics::kEnvironment),
      runtime::OutPort<msg::MagnetometerMeasurement>("meas", topics::kMagnetometerMeas, QosKind::kData, OutputRate::kEveryStep),
  });
  return table;
}

std::unique_ptr<Node> MakeMagnetometerNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<MagnetometerNode>(spec, scenario);
}

}  // namespace satsim::nodes
