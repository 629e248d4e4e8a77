// Paper 002's on-board side (fsw/orbit_executive.h): receives the uplinked telecommands, answers each with
// an ACK or NACK, executes them at their tagged times (the burn attitude to the plant's ideal-attitude
// input, the thrusters to the thruster device) and reports the executions and the orbit in telemetry.
// Navigation: the GNSS fix of the step (Earth-fixed, turned to N with the epoch's sidereal time).
#include <spdlog/spdlog.h>

#include <cmath>

#include "maintenance_nodes.h"
#include "satsim/fsw/orbit_executive.h"
#include "satsim/nodes/registry.h"
#include "satsim/astro/constants.h"
#include "satsim/astro/frames.h"
#include "satsim/astro/epoch.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using Eigen::Vector3d;

namespace {

class OrbitFswNode final : public Node {
 public:
  OrbitFswNode(const NodeSpec& spec, const Scenario& sc)
      : Node(spec.name, spec.spacecraft_id), epoch_(astro::Epoch::FromIsoUtc(sc.epoch_utc)), paced_(sc.mode == TimeMode::kPaced) {
    ConfigReader r = NodeConfig(spec, sc);
    telemetry_ns_ = static_cast<int64_t>(std::llround(r.Number("telemetry_period_s", 1.0, 86400.0, 3600.0) * 1e9));
    fsw::ExecutiveConfig c;
    c.aim_step = r.Number("aim_step_s", 1.0, 3600.0, 60.0);
    // Paced runs (docs/runtime.md): a node runs only at its own times, so a telecommand waits for the FSW's next
    // one; this makes it look at least this often (0: only at its telemetry, burns and queue times).
    poll_ns_ = static_cast<int64_t>(std::llround(r.Number("command_poll_s", 0.0, 3600.0, 0.0) * 1e9));
    c.limits.max_queue = static_cast<size_t>(r.Integer("max_queue", 1, 10000, 256));
    c.limits.sequence_window = static_cast<uint32_t>(r.Integer("sequence_window", 1, 1000000, 1024));
    c.limits.max_burn_s = r.Number("max_burn_s", 1.0, 86400.0, 6 * 3600.0);
    c.limits.max_lead_ns = static_cast<int64_t>(std::llround(r.Number("max_lead_days", 1.0, 3650.0, 400.0) * 86400e9));
    r.Finish();
    exec_ = fsw::OrbitExecutive(c);
    tc_ = &DeclareInput<msg::Telecommand>(OrbitFswPorts(), "tc");
    gnss_ = &DeclareInput<msg::GnssMeasurement>(OrbitFswPorts(), "gnss");
    thruster_ = &DeclareInput<msg::ThrusterStatus>(OrbitFswPorts(), "thruster");
    ack_out_ = &DeclareOutput<msg::TelecommandAck>(OrbitFswPorts(), "ack");
    valve_out_ = &DeclareOutput<msg::ThrusterCommand>(OrbitFswPorts(), "thruster_cmd");
    attitude_out_ = &DeclareOutput<msg::AttitudeCommand>(OrbitFswPorts(), "attitude");
    status_out_ = &DeclareOutput<msg::FswStatus>(OrbitFswPorts(), "status");
    telemetry_out_ = &DeclareOutput<msg::FswTelemetry>(OrbitFswPorts(), "telemetry");
  }

  int64_t Step(const StepContext& ctx) override {
    for (const auto& s : thruster_->samples()) propellant_ = s.propellant_mass(), have_propellant_ = true;
    // The fix of this step (the receiver runs at every step, before this node). Paced (docs/runtime.md): the
    // newest fix that came since the last one used, at its own time.
    bool fix_valid = false;
    const msg::GnssMeasurement* g = gnss_->latest();
    const bool fresh = g && (paced_ ? g->fix_time_ns() > last_fix_ns_ : g->fix_time_ns() == ctx.t_ns);
    if (fresh && g->valid()) {
      last_fix_ns_ = g->fix_time_ns();
      const auto pv = astro::EarthFixedToInertial(epoch_.Gmst(g->fix_time_ns()), Vector3d(g->p_EB_E().data()),
                                                  Vector3d(g->v_EB_E().data()));
      p_N_ = pv.p_NB_N;
      v_N_ = pv.v_NB_N;
      fix_valid = true;
    }
    bool report = ctx.t_ns >= next_telemetry_ns_;
    for (const auto& tc : tc_->samples()) {
      fsw::TcReport r;
      if (tc.spacecraft_id() != spacecraft_id()) {
        r = {tc.sequence_number(), false, false,
             "spacecraft_id = " + std::to_string(tc.spacecraft_id()) + " is not this spacecraft (" +
                 std::to_string(spacecraft_id()) + ")"};
      } else {
        fsw::TcFrame f;
        f.sequence_number = tc.sequence_number();
        f.command = static_cast<int32_t>(tc.command());
        f.exec_time_ns = tc.exec_time_ns();
        f.args.assign(tc.args().begin(), tc.args().end());
        f.crc32 = tc.crc32();
        r = exec_.Receive(f, ctx.t_ns);
      }
      if (r.accepted) {
        spdlog::info("fsw: ACK #{} {} for t = {:.1f} s ({} queued)", r.sequence_number,
                     fsw::TcName(static_cast<int32_t>(tc.command())), tc.exec_time_ns() * 1e-9, exec_.queue().pending());
      } else {
        spdlog::warn("fsw: NACK #{}: {}", r.sequence_number, r.reason);
      }
      Ack(r);
      report = true;
    }
    const fsw::OrbitExecutive::Actions a = exec_.Step(ctx.t_ns, p_N_, v_N_, fix_valid);
    for (const auto& r : a.reports) {
      if (r.executed) {
        spdlog::info("fsw: executed #{} ({})", r.sequence_number, fsw::OrbitModeName(exec_.mode()));
      } else {
        spdlog::warn("fsw: #{} not executed: {}", r.sequence_number, r.reason);
      }
      Ack(r);
      report = true;
    }
    for (const auto& v : a.valves) {
      msg::ThrusterCommand c;
      c.fire(v.fire);
      c.thruster(static_cast<uint16_t>(v.thruster));
      c.duration(v.duration);
      valve_out_->Write(c);
      spdlog::info("fsw: thruster {} {}{}", v.thruster, v.fire ? "on" : "off",
                   v.fire ? fmt::format(" for {:.1f} s", v.duration) : std::string());
    }
    if (a.attitude) {
      msg::AttitudeCommand c;
      c.q_NB() = {a.q_NB.w(), a.q_NB.x(), a.q_NB.y(), a.q_NB.z()};
      c.w_NB_B() = {0.0, 0.0, 0.0};
      attitude_out_->Write(c);
      ++attitude_commands_;
    }
    msg::FswStatus st;
    const bool burn = exec_.mode() == fsw::OrbitMode::kBurnAttitude || exec_.mode() == fsw::OrbitMode::kBurning;
    st.mode(burn ? msg::FSW_ORBIT_BURN : msg::FSW_STANDBY);
    st.measurements_received(fixes_ += fix_valid);
    status_out_->Write(st);
    if (report) Telemetry(fix_valid);
    // The periodic telemetry keeps its grid (multiples of the period) whatever else made this step, so that
    // it falls on the plant's steps and adds none of its own.
    if (ctx.t_ns >= next_telemetry_ns_) next_telemetry_ns_ = (ctx.t_ns / telemetry_ns_ + 1) * telemetry_ns_;
    const int64_t next = std::min(exec_.NextWake(), next_telemetry_ns_);
    return poll_ns_ > 0 ? std::min(next, (ctx.t_ns / poll_ns_ + 1) * poll_ns_) : next;
  }

  void Finalize(nlohmann::json& m) override {
    m["fsw_tc_accepted"] = exec_.queue().accepted();
    m["fsw_tc_rejected"] = exec_.queue().rejected() + nacks_other_;
    m["fsw_tc_executed"] = exec_.executed();
    m["fsw_tc_execution_failures"] = exec_.execution_failures();
    m["fsw_tc_pending_at_end"] = exec_.queue().pending();
    m["fsw_burns_started"] = exec_.burns();
    m["fsw_commanded_burn_time_s"] = exec_.commanded_burn_time();
    m["fsw_attitude_commands"] = attitude_commands_;
  }

 private:
  void Ack(const fsw::TcReport& r) {
    if (!r.accepted && r.reason.rfind("spacecraft_id", 0) == 0) ++nacks_other_;
    msg::TelecommandAck a;
    a.sequence_number(r.sequence_number);
    a.accepted(r.accepted);
    a.executed(r.executed);
    a.reason(r.reason.substr(0, 255));
    ack_out_->Write(a);
  }

  void Telemetry(bool fix_valid) {
    msg::FswTelemetry t;
    auto put = [&](const std::string& name, double value) {
      msg::TelemetryPoint p;
      p.name(name);
      p.value(value);
      t.points().push_back(p);
    };
    for (int i = 0; i < 3; ++i) put("p_NB_N[" + std::to_string(i) + "]", p_N_[i]);
    for (int i = 0; i < 3; ++i) put("v_NB_N[" + std::to_string(i) + "]", v_N_[i]);
    put("fix_valid", fix_valid);
    if (have_propellant_) put("propellant_mass", propellant_);
    put("mode", static_cast<double>(exec_.mode()));
    put("burn_axis", exec_.axis());
    put("tc_accepted", static_cast<double>(exec_.queue().accepted()));
    put("tc_rejected", static_cast<double>(exec_.queue().rejected()));
    put("tc_executed", static_cast<double>(exec_.executed()));
    put("tc_execution_failures", static_cast<double>(exec_.execution_failures()));
    put("tc_pending", static_cast<double>(exec_.queue().pending()));
    put("tc_last_sequence", exec_.queue().last_sequence());
    put("burns_started", static_cast<double>(exec_.burns()));
    telemetry_out_->Write(t);
  }

  astro::Epoch epoch_;
  bool paced_ = false;
  int64_t last_fix_ns_ = INT64_MIN;   // paced: the time of the last fix used
  int64_t telemetry_ns_ = 0;
  int64_t next_telemetry_ns_ = 0;
  int64_t poll_ns_ = 0;
  fsw::OrbitExecutive exec_;
  Vector3d p_N_ = Vector3d::Zero(), v_N_ = Vector3d::Zero();
  double propellant_ = 0;
  bool have_propellant_ = false;
  uint64_t fixes_ = 0, nacks_other_ = 0, attitude_commands_ = 0;   // nacks_other_: frames for another spacecraft
  Input<msg::Telecommand>* tc_;
  Input<msg::GnssMeasurement>* gnss_;
  Input<msg::ThrusterStatus>* thruster_;
  Output<msg::TelecommandAck>* ack_out_;
  Output<msg::ThrusterCommand>* valve_out_;
  Output<msg::AttitudeCommand>* attitude_out_;
  Output<msg::FswStatus>* status_out_;
  Output<msg::FswTelemetry>* telemetry_out_;
};

}  // namespace

const runtime::PortTable& OrbitFswPorts() {
  static const runtime::PortTable table = {
      runtime::InPort<msg::Telecommand>("tc", topics::kTelecommand, QosKind::kCommand),
      runtime::InPort<msg::GnssMeasurement>("gnss", topics::kGnssMeas),
      runtime::InPort<msg::ThrusterStatus>("thruster", topics::kThrusterStatus),
      runtime::OutPort<msg::TelecommandAck>("ack", topics::kTelecommandAck, QosKind::kCommand),
      runtime::OutPort<msg::ThrusterCommand>("thruster_cmd", topics::kThrusterCommand, QosKind::kCommand),
      runtime::OutPort<msg::AttitudeCommand>("attitude", topics::kAttitudeCommand),
      runtime::OutPort<msg::FswStatus>("status", topics::kFswStatus, QosKind::kData, OutputRate::kEveryStep),
      runtime::OutPort<msg::FswTelemetry>("telemetry", topics::kFswTelemetry),
  };
  return table;
}

std::unique_ptr<Node> MakeOrbitFswNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<OrbitFswNode>(spec, scenario);
}

}  // namespace satsim::nodes
