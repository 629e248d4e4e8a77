#include "device_nodes.h"

#include <cmath>
#include <stdexcept>

#include "device_node.h"
#include "satsim/devices/attitude_sensor.h"
#include "satsim/devices/cmg.h"
#include "satsim/devices/gnss.h"
#include "satsim/devices/magnetorquer.h"
#include "satsim/devices/solar_array_drive.h"
#include "satsim/devices/thruster.h"
#include "satsim/plant/constants.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using Eigen::Vector3d;

namespace {

constexpr double kDeg = constants::kDegToRad;

// ------------------------------------------------------------------------------------------ GNSS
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
    truth_ = &DeclareInput<msg::PlantTruth>("truth", topics::kPlantTruth);
    env_ = &DeclareInput<msg::Environment>("environment", topics::kEnvironment);
    out_ = &DeclareOutput<msg::GnssMeasurement>("meas", topics::kGnssMeas, QosKind::kData, OutputRate::kEveryStep);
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

// ------------------------------------------------------------------------------ attitude sensor
class AttitudeSensorNode final : public DeviceNode {
 public:
  AttitudeSensorNode(const NodeSpec& spec, const Scenario& sc) : DeviceNode(spec, sc) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = PeriodFromRate(r, 10.0);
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
    truth_ = &DeclareInput<msg::PlantTruth>("truth", topics::kPlantTruth);
    out_ = &DeclareOutput<msg::AttitudeMeasurement>("meas", topics::kAttitudeMeas, QosKind::kData, OutputRate::kEveryStep);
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

// ---------------------------------------------------------------------------------- magnetorquers
class MagnetorquerNode final : public DeviceNode {
 public:
  MagnetorquerNode(const NodeSpec& spec, const Scenario& sc) : DeviceNode(spec, sc) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = PeriodFromRate(r, 1.0);
    c_.max_dipole = r.Number("max_dipole_Am2", 1e-6, 1e5, 50.0);
    c_.time_constant = r.Number("time_constant_s", 0.0, 1e3, 0.0);
    c_.power_at_max = r.Number("power_at_max_W", 0.0, 1e4, 5.0);
    c_.noise_sigma = r.Number("noise_sigma_Am2", 0.0, 1e4, 0.0);
    c_.failure_bias_B = r.Vector3("failure_bias_Am2", -1e5, 1e5, Vector3d::Zero());
    c_.failure_noise_factor = r.Number("failure_noise_factor", 1.0, 1e6, 10.0);
    c_.seed = static_cast<uint64_t>(r.Integer("seed", 0, INT64_MAX, 1));
    schedule_ = ReadFailureSchedule(r, &c_.health);
    r.Finish();
    model_ = std::make_unique<devices::Magnetorquers>(c_);
    cmd_ = &DeclareInput<msg::MagnetorquerCommand>("cmd", topics::kMtbCommand, QosKind::kCommand);
    act_ = &DeclareOutput<msg::MagnetorquerActuation>("actuation", topics::kMtbActuation, QosKind::kData,
                                                     OutputRate::kEveryStep);
    status_ = &DeclareOutput<msg::MagnetorquerStatus>("status", topics::kMtbStatus, QosKind::kData,
                                                     OutputRate::kEveryStep);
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

// ------------------------------------------------------------------------------------------ CMGs
class CmgNode final : public DeviceNode {
 public:
  CmgNode(const NodeSpec& spec, const Scenario& sc) : DeviceNode(spec, sc) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = PeriodFromRate(r, 10.0);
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
    cmd_ = &DeclareInput<msg::CmgCommand>("cmd", topics::kCmgCommand, QosKind::kCommand);
    truth_ = &DeclareInput<msg::PlantTruth>("truth", topics::kPlantTruth);
    act_ = &DeclareOutput<msg::CmgActuation>("actuation", topics::kCmgActuation, QosKind::kData, OutputRate::kEveryStep);
    status_ = &DeclareOutput<msg::CmgStatus>("status", topics::kCmgStatus, QosKind::kData, OutputRate::kEveryStep);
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

// ------------------------------------------------------------------------------- solar-array drive
class SolarArrayDriveNode final : public DeviceNode {
 public:
  SolarArrayDriveNode(const NodeSpec& spec, const Scenario& sc) : DeviceNode(spec, sc) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = PeriodFromRate(r, 1.0);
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
    cmd_ = &DeclareInput<msg::SolarArrayCommand>("cmd", topics::kSadCommand, QosKind::kCommand);
    act_ = &DeclareOutput<msg::SolarArrayActuation>("actuation", topics::kSadActuation, QosKind::kData,
                                                   OutputRate::kEveryStep);
    status_ = &DeclareOutput<msg::SolarArrayStatus>("status", topics::kSadStatus, QosKind::kData, OutputRate::kEveryStep);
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

// -------------------------------------------------------------------------------------- thruster
// One thruster, or a set of them (`thrusters: [{direction_B, position_B_m}, ...]`, at most 8) sharing
// the thrust, Isp, minimum on-time and one propellant tank: paper 002's spacecraft fires along either
// direction of body Y and Z. A command names the thruster by its index in the set. The actuation is the
// set's resultant: thrust |F|, direction F/|F|, and the thrust-weighted mean application point (exact
// when one thruster fires, or parallel ones).
class ThrusterNode final : public DeviceNode {
 public:
  ThrusterNode(const NodeSpec& spec, const Scenario& sc) : DeviceNode(spec, sc) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = PeriodFromRate(r, 1.0);
    c_.thrust = r.Number("thrust_N", 0.0, 1e5);
    c_.isp = r.Number("isp_s", 1.0, 1e5);
    c_.min_on_time = r.Number("min_on_time_s", 0.0, 1e5, 1.0);
    c_.propellant_mass = r.Number("propellant_kg", 0.0, 1e6);
    c_.failure_thrust_factor = r.Number("failure_thrust_factor", 0.0, 10.0, 0.5);
    schedule_ = ReadFailureSchedule(r, &c_.health);
    auto add = [&](ConfigReader& t) {
      devices::ThrusterConfig c = c_;
      c.u_thrust_B = t.Vector3("direction_B", -1.0, 1.0, Vector3d::UnitZ());
      if (c.u_thrust_B.norm() < 1e-6) t.Fail("direction_B", "must not be the zero vector");
      c.p_BT_B = t.Vector3("position_B_m", -100.0, 100.0, Vector3d::Zero());
      models_.push_back(std::make_unique<devices::Thruster>(c));
    };
    // every_step: the device runs at every step of the run (a command takes effect at the step it is
    // written at, whatever the step grid) and accounts the propellant of each interval afterwards; it
    // asks for a step of its own when a valve closes by itself or the tank runs dry.
    every_step_ = r.Bool("every_step", false);
    if (every_step_ && r.Has("rate_hz")) r.Fail("rate_hz", "and every_step both given: give one");
    if (every_step_) RunEveryStep();
    if (r.Has("thrusters")) {
      if (r.Has("direction_B") || r.Has("position_B_m")) {
        r.Fail("direction_B", "and thrusters both given: give each thruster's direction in thrusters");
      }
      for (ConfigReader& t : r.Sequence("thrusters")) {
        add(t);
        t.Finish();
      }
      if (models_.empty() || models_.size() > 8) r.Fail("thrusters", "must list 1 to 8 thrusters");
    } else {
      add(r);
    }
    r.Finish();
    cmd_ = &DeclareInput<msg::ThrusterCommand>("cmd", topics::kThrusterCommand, QosKind::kCommand);
    act_ = &DeclareOutput<msg::ThrusterActuation>("actuation", topics::kThrusterActuation, QosKind::kData,
                                                 OutputRate::kEveryStep);
    status_ = &DeclareOutput<msg::ThrusterStatus>("status", topics::kThrusterStatus, QosKind::kData,
                                                 OutputRate::kEveryStep);
  }

  int64_t Step(const StepContext& ctx) override {
    if (every_step_) AccountLastInterval(ctx);   // with the valves as they were, before this step's commands
    ApplyFailures(ctx, [&](devices::Health h) {
      devices::CommandResult res;
      for (auto& m : models_) res = m->SetHealth(h);
      return res;
    });
    ApplyCommands(*cmd_, "thruster command", [&](const msg::ThrusterCommand& c) {
      if (c.thruster() >= models_.size()) {
        return devices::CommandResult::Reject("thruster = " + std::to_string(c.thruster()) + " is not in the set (0.." +
                                              std::to_string(models_.size() - 1) + ")");
      }
      return models_[c.thruster()]->Command(c.header().sim_time_ns() * 1e-9, c.fire(), c.duration());
    });
    return every_step_ ? StepEvery(ctx) : StepPeriodic(ctx);
  }

  // Every step: the interval just ended is accounted with the valves as they were over it (the plant
  // held this device's last actuation), then the actuation for the coming interval is written.
  void AccountLastInterval(const StepContext& ctx) {
    if (last_t_ns_ >= 0 && ctx.t_ns > last_t_ns_) DrawFromTank(last_t_ns_ * 1e-9, (ctx.t_ns - last_t_ns_) * 1e-9);
    last_t_ns_ = ctx.t_ns;
  }

  int64_t StepEvery(const StepContext& ctx) {
    std::vector<devices::ThrusterOutput> each;
    int64_t next = kNever;
    for (auto& m : models_) {
      m->Settle(ctx.t());
      each.push_back({m->thrust_now(), m->mass_flow_now()});
      const double change = m->NextChange(ctx.t());
      if (std::isfinite(change)) next = std::min(next, std::max(ctx.t_ns + 1, static_cast<int64_t>(std::ceil(change * 1e9))));
    }
    Publish(each);
    return next;
  }

  int64_t StepPeriodic(const StepContext& ctx) {
    // The interval until this node runs again: its period, or sooner when a valve must change.
    int64_t next = ctx.t_ns + period_ns_;
    for (const auto& m : models_) {
      const double change = m->NextChange(ctx.t());
      if (std::isfinite(change) && change * 1e9 < next) {
        next = std::max(ctx.t_ns + 1, static_cast<int64_t>(std::ceil(change * 1e9)));
      }
    }
    Publish(DrawFromTank(ctx.t(), (next - ctx.t_ns) * 1e-9));
    return next;
  }

  // One tank: each valve draws over [t, t + dt) from what the ones before it left; then all hold the rest.
  std::vector<devices::ThrusterOutput> DrawFromTank(double t, double dt) {
    std::vector<devices::ThrusterOutput> each;
    for (size_t i = 0; i < models_.size(); ++i) {
      if (i > 0) models_[i]->set_propellant_mass(models_[i - 1]->propellant_mass());
      each.push_back(models_[i]->Output(t, dt));
    }
    for (auto& m : models_) m->set_propellant_mass(models_.back()->propellant_mass());
    return each;
  }

  // The set's resultant (thrust |F| along F/|F|, the thrust-weighted mean point) and its status, from each
  // thruster's thrust and flow over the coming interval.
  void Publish(const std::vector<devices::ThrusterOutput>& each) {
    Vector3d force_B = Vector3d::Zero(), moment_point_B = Vector3d::Zero();
    double thrust_sum = 0, mass_flow = 0;
    uint32_t open_mask = 0;
    for (size_t i = 0; i < models_.size(); ++i) {
      const auto& c = models_[i]->config();
      force_B += each[i].thrust * c.u_thrust_B;
      moment_point_B += each[i].thrust * c.p_BT_B;
      thrust_sum += each[i].thrust;
      mass_flow += each[i].mass_flow;
      if (models_[i]->valve_open()) open_mask |= 1u << i;
    }
    msg::ThrusterActuation a;
    a.thrust(force_B.norm());
    a.mass_flow(mass_flow);
    const Vector3d u = force_B.norm() > 0 ? Vector3d(force_B.normalized()) : models_[0]->config().u_thrust_B;
    const Vector3d p = thrust_sum > 0 ? Vector3d(moment_point_B / thrust_sum) : models_[0]->config().p_BT_B;
    for (int i = 0; i < 3; ++i) {
      a.u_thrust_B()[i] = u[i];
      a.p_BT_B()[i] = p[i];
    }
    act_->Write(a);
    msg::ThrusterStatus s;
    s.valve_open(open_mask != 0);
    s.valves_open_mask(open_mask);
    s.thrust(force_B.norm());
    s.propellant_mass(models_.back()->propellant_mass());
    double on_time = 0;
    for (const auto& m : models_) on_time += m->on_time();
    s.on_time(on_time);
    StampLastCommand(s);
    s.health(HealthToMsg(models_[0]->health()));
    status_->Write(s);
  }

  void Finalize(nlohmann::json& m) override {
    FinalizeCommon(m);
    double on_time = 0, impulse = 0;
    for (const auto& t : models_) {
      on_time += t->on_time();
      impulse += t->impulse();
    }
    m["thruster_on_time_s"] = on_time;
    m["thruster_impulse_Ns"] = impulse;
    m["thruster_propellant_used_kg"] = c_.propellant_mass - models_.back()->propellant_mass();
  }

 private:
  devices::ThrusterConfig c_;
  std::vector<std::unique_ptr<devices::Thruster>> models_;
  int64_t period_ns_;
  bool every_step_ = false;
  int64_t last_t_ns_ = -1;
  Input<msg::ThrusterCommand>* cmd_;
  Output<msg::ThrusterActuation>* act_;
  Output<msg::ThrusterStatus>* status_;
};

}  // namespace

std::unique_ptr<Node> MakeGnssNode(const NodeSpec& s, const Scenario& sc) { return std::make_unique<GnssNode>(s, sc); }
std::unique_ptr<Node> MakeAttitudeSensorNode(const NodeSpec& s, const Scenario& sc) {
  return std::make_unique<AttitudeSensorNode>(s, sc);
}
std::unique_ptr<Node> MakeMagnetorquerNode(const NodeSpec& s, const Scenario& sc) {
  return std::make_unique<MagnetorquerNode>(s, sc);
}
std::unique_ptr<Node> MakeCmgNode(const NodeSpec& s, const Scenario& sc) { return std::make_unique<CmgNode>(s, sc); }
std::unique_ptr<Node> MakeSolarArrayDriveNode(const NodeSpec& s, const Scenario& sc) {
  return std::make_unique<SolarArrayDriveNode>(s, sc);
}
std::unique_ptr<Node> MakeThrusterNode(const NodeSpec& s, const Scenario& sc) { return std::make_unique<ThrusterNode>(s, sc); }

}  // namespace satsim::nodes
