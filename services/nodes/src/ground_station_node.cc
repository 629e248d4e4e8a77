// Paper 002's ground station in the loop (docs/ground.md): hears the FSW's telemetry, plans the orbit
// corrections with the planner library every cycle from the downlinked orbit, uplinks them as
// time-tagged telecommands and follows their ACKs. It also relays an operator's telecommands
// (`satsim-ground uplink PLAN` publishes them on satsim/ground/uplink from outside the scenario).
//
// Planning as SimulateMaintenance does (the library reference): at t = 0, cycle, 2 cycle, ... from the
// state at t, the burns starting within [t, t + cycle) are uplinked; the next cycle plans again.
#include <spdlog/spdlog.h>

#include <cmath>
#include <map>

#include "maintenance_nodes.h"
#include "satsim/link/telecommand_frame.h"
#include "satsim/ground/telecommand_plan.h"
#include "satsim/nodes/registry.h"
#include "satsim/astro/constants.h"
#include "satsim/astro/kepler.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;

namespace {

class GroundStationNode final : public Node {
 public:
  GroundStationNode(const NodeSpec& spec, const Scenario& sc)
      : Node(spec.name, spec.spacecraft_id), epoch_(astro::Epoch::FromIsoUtc(sc.epoch_utc)) {
    setup_ = ReadMaintenanceSetup(sc);
    ConfigReader r = NodeConfig(spec, sc);
    for (const char* k : {"planner", "cycle_days", "maintenance"}) r.Has(k);   // read by ReadMaintenanceSetup
    contact_ns_ = static_cast<int64_t>(std::llround(r.Number("contact_period_s", 1.0, 86400.0, 3600.0) * 1e9));
    next_sequence_ = static_cast<uint32_t>(r.Integer("first_sequence", 1, 1000000000, 1));
    r.Finish();
    telemetry_ = &DeclareInput<msg::FswTelemetry>(GroundStationPorts(), "telemetry");
    acks_ = &DeclareInput<msg::TelecommandAck>(GroundStationPorts(), "acks");
    uplink_ = &DeclareInput<msg::Telecommand>(GroundStationPorts(), "uplink");
    uplink_->AcceptExternal();
    tc_out_ = &DeclareOutput<msg::Telecommand>(GroundStationPorts(), "tc");
    plan_out_ = &DeclareOutput<msg::CorrectionPlan>(GroundStationPorts(), "plan");
  }

  void Initialize(const InitContext&) override {
    const astro::CartesianState c = astro::ElementsToCartesian(setup_.initial, constants::kEgm96_Mu);
    ref_ = ground::ReferenceOf(epoch_, {c.p_NB_N, c.v_NB_N, setup_.mass}, setup_.config);
    spdlog::info("ground: planner '{}', cycle {:.1f} days, h_pi band [{:.0f}, {:.0f}] km, |RAAN-drift deviation| <= {:.2f} deg, "
                 "nominal drift {:.5f} deg/day",
                 setup_.planner, setup_.cycle / 86400, setup_.config.hp_min_km, setup_.config.hp_max_km,
                 setup_.config.raan_dev_max_deg, ref_.rate * 180 / M_PI * 86400);
  }

  int64_t Step(const StepContext& ctx) override {
    for (const auto& a : acks_->samples()) OnAck(a);
    for (const auto& t : telemetry_->samples()) OnTelemetry(t);
    for (const auto& tc : uplink_->samples()) Relay(tc);
    const int64_t cycle_ns = static_cast<int64_t>(std::llround(setup_.cycle * 1e9));
    if (setup_.planner != "none" && ctx.t_ns >= next_cycle_ns_) {
      Plan(ctx, cycle_ns);
      next_cycle_ns_ += cycle_ns;
    }
    int64_t next = (ctx.t_ns / contact_ns_ + 1) * contact_ns_;   // contacts on a fixed grid
    if (setup_.planner != "none") next = std::min(next, next_cycle_ns_);
    return next;
  }

  void Finalize(nlohmann::json& m) override {
    m["ground_plans"] = plans_;
    m["ground_planned_burns"] = planned_burns_;
    m["ground_planned_dv_mps"] = planned_dv_;
    m["ground_telecommands_sent"] = sent_;
    m["ground_telecommands_relayed"] = relayed_;
    m["ground_acks"] = acked_;
    m["ground_nacks"] = nacked_;
    m["ground_executed"] = executed_;
    m["ground_execution_failures"] = execution_failures_;
  }

 private:
  void OnAck(const msg::TelecommandAck& a) {
    if (a.executed()) {
      ++executed_;
      return;
    }
    if (a.accepted() && a.reason().size() > 0) {   // accepted, then not executable at its time
      ++execution_failures_;
      spdlog::warn("ground: telecommand #{} accepted but not executed: {}", a.sequence_number(), a.reason().to_string());
      return;
    }
    if (a.accepted()) {
      ++acked_;
    } else {
      ++nacked_;
      spdlog::warn("ground: NACK for telecommand #{}: {}", a.sequence_number(), a.reason().to_string());
    }
  }

  void OnTelemetry(const msg::FswTelemetry& t) {
    std::map<std::string, double> v;
    for (const auto& p : t.points()) v[p.name().to_string()] = p.value();
    const char* need[] = {"p_NB_N[0]", "p_NB_N[1]", "p_NB_N[2]", "v_NB_N[0]", "v_NB_N[1]", "v_NB_N[2]", "fix_valid"};
    for (const char* n : need) {
      if (!v.count(n)) return;   // a telemetry frame without the orbit: nothing to plan from
    }
    if (v["fix_valid"] == 0) return;
    orbit_.p_NB_N = {v["p_NB_N[0]"], v["p_NB_N[1]"], v["p_NB_N[2]"]};
    orbit_.v_NB_N = {v["v_NB_N[0]"], v["v_NB_N[1]"], v["v_NB_N[2]"]};
    // Mass: the start mass less the propellant used (the thruster's tank as the FSW reports it).
    orbit_.mass = setup_.mass - (v.count("propellant_mass") ? setup_.propellant - v["propellant_mass"] : 0.0);
    orbit_t_ns_ = t.header().sim_time_ns();
    have_orbit_ = true;
  }

  void Relay(const msg::Telecommand& in) {
    msg::Telecommand tc = in;
    spdlog::info("ground: relaying operator telecommand #{} ({}) from '{}' for t = {:.1f} s", tc.sequence_number(),
                 link::TcName(static_cast<int32_t>(tc.command())), in.header().source_node().to_string(),
                 tc.exec_time_ns() * 1e-9);
    tc_out_->Write(tc);
    ++relayed_;
    // The planner's numbering continues above what was relayed (the FSW refuses a number not above the last).
    // (In 64 bits: a relayed 4294967295 must not wrap the planner's numbering to 0.)
    const uint64_t after = static_cast<uint64_t>(tc.sequence_number()) + 1;
    next_sequence_ = static_cast<uint32_t>(std::min<uint64_t>(std::max<uint64_t>(next_sequence_, after), UINT32_MAX));
  }

  void Plan(const StepContext& ctx, int64_t cycle_ns) {
    if (!have_orbit_) {
      spdlog::warn("ground: no orbit telemetry yet at t = {:.0f} s: cycle not planned", ctx.t());
      return;
    }
    astro::OrbitState s = orbit_;
    if (orbit_t_ns_ != ctx.t_ns) {
      // The latest downlinked orbit is older than now: predicted to now.
      astro::OrbitPropagator prop(setup_.config.forces, epoch_, s, {}, orbit_t_ns_ * 1e-9, false);
      prop.PropagateTo(ctx.t());
      s = prop.state();
    }
    const double t0 = ctx.t(), t1 = (ctx.t_ns + cycle_ns) * 1e-9;
    const auto all = ground::PlanCorrections(epoch_, s, t0, setup_.config, ref_.rate, ref_.raan_ref, ref_.t_ref,
                                             setup_.planner == "naive");
    std::vector<ground::PlannedBurn> burns;
    for (const auto& b : all) {
      if (b.t_start >= t0 && b.t_start < t1) burns.push_back(b);
    }
    ++plans_;
    const auto frames = ground::BurnsToTelecommands(burns, next_sequence_, setup_.settle);
    msg::CorrectionPlan plan;
    plan.plan_id(static_cast<uint32_t>(plans_));
    const ground::BurnsCost cost = ground::CostOfBurns(burns, setup_.config.thrust, setup_.config.isp, s.mass);
    const double dv = cost.total_dv, propellant = cost.propellant;
    for (const auto& b : burns) {
      spdlog::info("ground: plan {}: burn at t = {:.0f} s ({:.2f} days), {:.0f} s, dv {:+.3f} m/s, attitude {}, rule '{}'",
                   plans_, b.t_start, b.t_start / 86400, b.duration, b.dv, b.attitude, b.rule);
    }
    for (const auto& f : frames) {
      msg::Telecommand tc;
      tc.sequence_number(f.sequence_number);
      tc.command(static_cast<msg::TelecommandId>(f.command));
      tc.exec_time_ns(f.exec_time_ns);
      for (double a : f.args) tc.args().push_back(a);
      tc.crc32(f.crc32);
      tc_out_->Write(tc);
      ++sent_;
      msg::PlannedCommand pc;
      pc.command(tc.command());
      pc.exec_time_ns(f.exec_time_ns);
      pc.args(tc.args());
      plan.commands().push_back(pc);
      next_sequence_ = f.sequence_number + 1;
    }
    plan.total_dv(dv);
    plan.propellant_mass(propellant);
    plan_out_->Write(plan);
    planned_burns_ += burns.size();
    planned_dv_ += dv;
    spdlog::info("ground: plan {} at t = {:.0f} s: {} burns, {:.3f} m/s, {:.3f} kg, {} telecommands uplinked", plans_, t0,
                 burns.size(), dv, propellant, frames.size());
  }

  astro::Epoch epoch_;
  MaintenanceSetup setup_;
  ground::MaintenanceReference ref_;
  int64_t contact_ns_ = 0;
  int64_t next_cycle_ns_ = 0;
  uint32_t next_sequence_ = 1;
  astro::OrbitState orbit_;
  int64_t orbit_t_ns_ = 0;
  bool have_orbit_ = false;
  uint64_t plans_ = 0, planned_burns_ = 0, sent_ = 0, relayed_ = 0, acked_ = 0, nacked_ = 0, executed_ = 0,
           execution_failures_ = 0;
  double planned_dv_ = 0;
  Input<msg::FswTelemetry>* telemetry_;
  Input<msg::TelecommandAck>* acks_;
  Input<msg::Telecommand>* uplink_;
  Output<msg::Telecommand>* tc_out_;
  Output<msg::CorrectionPlan>* plan_out_;
};

}  // namespace

const runtime::PortTable& GroundStationPorts() {
  static const runtime::PortTable table = {
      runtime::InPort<msg::FswTelemetry>("telemetry", topics::kFswTelemetry),
      runtime::InPort<msg::TelecommandAck>("acks", topics::kTelecommandAck, QosKind::kCommand),
      runtime::InPort<msg::Telecommand>("uplink", topics::kGroundUplink, QosKind::kCommand),
      runtime::OutPort<msg::Telecommand>("tc", topics::kTelecommand, QosKind::kCommand),
      runtime::OutPort<msg::CorrectionPlan>("plan", topics::kCorrectionPlan, QosKind::kState),
  };
  return table;
}

std::unique_ptr<Node> MakeGroundStationNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<GroundStationNode>(spec, scenario);
}

}  // namespace satsim::nodes
