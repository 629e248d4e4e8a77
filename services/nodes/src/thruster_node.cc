// The emulated thruster node (docs/hardware.md: its topics, rate, units and frames).
#include <cmath>
#include <stdexcept>

#include "device_node.h"
#include "device_kinds.h"
#include "satsim/astro/constants.h"
#include "satsim/devices/thruster.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using Eigen::Vector3d;

namespace {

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
    cmd_ = &DeclareInput<msg::ThrusterCommand>(ThrusterPorts(), "cmd");
    act_ = &DeclareOutput<msg::ThrusterActuation>(ThrusterPorts(), "actuation");
    status_ = &DeclareOutput<msg::ThrusterStatus>(ThrusterPorts(), "status");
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

const runtime::PortTable& ThrusterPorts() {
  static const runtime::PortTable table = runtime::Join(DevicePorts(), {
      runtime::InPort<msg::ThrusterCommand>("cmd", topics::kThrusterCommand, QosKind::kCommand),
      runtime::OutPort<msg::ThrusterActuation>("actuation", topics::kThrusterActuation, QosKind::kData, OutputRate::kEveryStep),
      runtime::OutPort<msg::ThrusterStatus>("status", topics::kThrusterStatus, QosKind::kData, OutputRate::kEveryStep),
  });
  return table;
}

std::unique_ptr<Node> MakeThrusterNode(const NodeSpec& s, const Scenario& sc) { return std::make_unique<ThrusterNode>(s, sc); }

}  // namespace satsim::nodes
