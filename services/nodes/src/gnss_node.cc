// The emulated GNSS node (docs/hardware.md: its topics, rate, units and frames).
#include <cmath>
#include <stdexcept>

#include "device_node.h"
#include "device_kinds.h"
#include "satsim/astro/constants.h"
#include "satsim/devices/gnss.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using Eigen::Vector3d;

namespace {

using constants::kDeg;

class GnssNode final : public DeviceNode {
 public:
  GnssNode(const NodeSpec& spec, const Scenario& sc) : DeviceNode(spec, sc) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = PeriodFromRate(r, 1.0);
    c_.rate_hz = 1e9 / period_ns_;
    c_.position_sigma = r.Number("position_sigma_m", 0.0, 1e5, 0.0);
    c_.velocity_sigma = r.Number("velocity_sigma_mps", 0.0, 1e3, 0.0);
    c_.attitude_sigma = r.Number("attitude_sigma_arcsec", 0.0, 1e6, 0.0) * kDeg / 3600.0;
    c_.failure_position_bias_E = r.Vector3("failure_position_bias_m", -1e7, 1e7, Vector3d::Zero());
    c_.failure_noise_factor = r.Number("failure_noise_factor", 1.0, 1e6, 10.0);
    c_.seed = static_cast<uint64_t>(r.Integer("seed", 0, INT64_MAX, 1));
    if (r.Has("outages")) {
      for (ConfigReader& o : r.Sequence("outages")) {
        devices::GnssOutage g{o.Number("start_s", 0, 1e10), o.Number("end_s", 0, 1e10)};
        if (!(g.end_s > g.start_s)) o.Fail("end_s", "must be later than start_s");
        o.Finish();
        c_.outages.push_back(g);
      }
    }
    schedule_ = ReadFailureSchedule(r, &c_.health);
    device_id_ = static_cast<uint16_t>(r.Integer("device_id", 0, 65535, 0));
    // every_step: a fix at every step of the run (whatever its length) instead of at rate_hz.
    every_step_ = r.Bool("every_step", false);
    if (every_step_ && r.Has("rate_hz")) r.Fail("rate_hz", "and every_step both given: give one");
    if (every_step_) RunEveryStep();
    r.Finish();
    model_ = std::make_unique<devices::GnssReceiver>(c_);
    truth_ = &DeclareInput<msg::PlantTruth>(GnssPorts(), "truth");
    env_ = &DeclareInput<msg::Environment>(GnssPorts(), "environment");
    out_ = &DeclareOutput<msg::GnssMeasurement>(GnssPorts(), "meas");
  }

  int64_t Step(const StepContext& ctx) override {
    ApplyFailures(ctx, [&](devices::Health h) { return model_->SetHealth(h); });
    const msg::PlantTruth* t = truth_->latest();
    const msg::Environment* e = env_->latest();
    if (!t || !e || t->header().sim_time_ns() != ctx.t_ns || e->header().sim_time_ns() != ctx.t_ns) {
      throw std::runtime_error("no plant truth and environment for this step");
    }
    const auto truth = devices::GnssTruth::FromInertial(
        Vector3d(t->p_NB_N().data()), Vector3d(t->v_NB_N().data()),
        Eigen::Quaterniond(t->q_NB()[0], t->q_NB()[1], t->q_NB()[2], t->q_NB()[3]), e->gmst(),
        constants::kIers2010_EarthRate);
    const devices::GnssFix f = model_->Measure(ctx.t(), truth);
    msg::GnssMeasurement m;
    m.device_id(device_id_);
    for (int i = 0; i < 3; ++i) {
      m.p_EB_E()[i] = f.p_EB_E[i];
      m.v_EB_E()[i] = f.v_EB_E[i];
    }
    m.q_EB() = {f.q_EB.w(), f.q_EB.x(), f.q_EB.y(), f.q_EB.z()};
    m.fix_time_ns(ctx.t_ns);
    m.valid(f.valid);
    m.health(HealthToMsg(model_->health()));
    out_->Write(m);
    ++fixes_;
    if (!f.valid) ++invalid_;
    return every_step_ ? kNever : ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& m) override {
    FinalizeCommon(m);
    m["gnss_fixes"] = fixes_;
    m["gnss_invalid_fixes"] = invalid_;
  }

 private:
  devices::GnssConfig c_;
  std::unique_ptr<devices::GnssReceiver> model_;
  int64_t period_ns_;
  bool every_step_ = false;
  uint16_t device_id_ = 0;
  uint64_t fixes_ = 0, invalid_ = 0;
  Input<msg::PlantTruth>* truth_;
  Input<msg::Environment>* env_;
  Output<msg::GnssMeasurement>* out_;
};

}  // namespace

const runtime::PortTable& GnssPorts() {
  static const runtime::PortTable table = runtime::Join(DevicePorts(), {
      runtime::InPort<msg::PlantTruth>("truth", topics::kPlantTruth),
      runtime::InPort<msg::Environment>("environment", topics::kEnvironment),
      runtime::OutPort<msg::GnssMeasurement>("meas", topics::kGnssMeas, QosKind::kData, OutputRate::kEveryStep),
  });
  return table;
}

std::unique_ptr<Node> MakeGnssNode(const NodeSpec& s, const Scenario& sc) { return std::make_unique<GnssNode>(s, sc); }

}  // namespace satsim::nodes
