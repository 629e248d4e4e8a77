// The safe-mode flight software of paper 000 as a node: GNSS, magnetometer and solar-array status in,
// magnetorquer and solar-array commands and the FSW status out. It never reads plant truth.
#include <spdlog/spdlog.h>

#include <cmath>

#include "safe_mode_nodes.h"
#include "satsim/fsw/safe_mode.h"
#include "satsim/nodes/registry.h"
#include "satsim/astro/constants.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using Eigen::Vector3d;

namespace {

using constants::kDeg;

msg::FswMode ModeOf(fsw::SafeStage s) {
  switch (s) {
    case fsw::SafeStage::kRateDamping: return msg::FSW_SAFE_RATE_DAMPING;
    case fsw::SafeStage::kSunAcquisition: return msg::FSW_SAFE_SUN_ACQUISITION;
    case fsw::SafeStage::kAveraging: return msg::FSW_SAFE_AVERAGING;
    default: return msg::FSW_SAFE_PANEL_TURN;
  }
}

class SafeModeNode final : public Node {
 public:
  SafeModeNode(const NodeSpec& spec, const Scenario& sc) : Node(spec.name, spec.spacecraft_id) {
    ConfigReader r = NodeConfig(spec, sc);
    fsw::SafeModeConfig c;
    c.epoch_utc = sc.epoch_utc;
    period_ns_ = static_cast<int64_t>(std::llround(r.Number("period_s", 1e-3, 60.0, 1.0) * 1e9));
    c.T_u = r.Number("T_u_s", 1.0, 600.0, 16.0);
    if (std::fmod(c.T_u * 1e9, static_cast<double>(period_ns_)) > 1.0) r.Fail("T_u_s", "must be a whole number of periods");
    c.m_max = r.Number("l_max_Am2", 1e-3, 1e4, 50.0);
    c.c_s = r.Number("c_s", 0.0, 1.0, 0.7);
    c.prototype.natural_frequency = r.Number("natural_frequency_radps", 1e-5, 1.0, c.prototype.natural_frequency);
    c.prototype.damping = r.Number("damping", 0.05, 0.99, c.prototype.damping);
    c.prototype.third_pole = r.Number("third_pole_radps", 1e-5, 1.0, c.prototype.third_pole);
    c.J_parked = Vector3d(r.Vector3("inertia_parked_kgm2", 1e-6, 1e9, Vector3d(812, 587, 910))).asDiagonal();
    c.panel_J = r.Vector3("panel_inertia_kgm2", 0.0, 1e6, Vector3d(16, 8, 10));
    c.rate_threshold = r.Number("rate_threshold_degps", 1e-4, 10.0, 0.1) * kDeg;
    c.rate_damping_gain = r.Number("rate_damping_gain_per_s", 0.0, 10.0, c.rate_damping_gain);
    c.e0_threshold = r.Number("e0_threshold", 0.0, 1.0, 0.9);
    c.first_averaging_orbit = static_cast<int>(r.Integer("first_averaging_orbit", 1, 1000, 4));
    c.averaging_orbits = static_cast<int>(r.Integer("averaging_orbits", 1, 1000, 3));
    c.panel_turn_period_days = r.Number("panel_turn_period_days", 0.01, 365.0, 15.2);
    const std::string retarget = r.Choice("retarget", {"mean_b2", "sun", "offset_compensated"}, "mean_b2");
    c.retarget = retarget == "sun"                  ? fsw::Retarget::kSun
                 : retarget == "offset_compensated" ? fsw::Retarget::kOffsetCompensated
                                                    : fsw::Retarget::kMeanB2;
    c.panel_reference = r.Choice("panel_reference", {"mean_b2", "mean_sun"}, "mean_b2") == "mean_sun"
                            ? fsw::PanelReference::kMeanSun
                            : fsw::PanelReference::kMeanB2;
    c.magnetometer_filter_samples = static_cast<int>(r.Integer("magnetometer_filter_samples", 1, 1000, 4));
    c.eclipse_margin_s = r.Number("eclipse_margin_s", 0.0, 600.0, 2.0);
    c.rate_window_s = r.Number("rate_window_s", 1.0, 600.0, 16.0);
    c.gravity_gradient_feedforward = r.Bool("gravity_gradient_feedforward", false);
    r.Finish();
    safe_ = std::make_unique<fsw::SafeMode>(c);
    gnss_ = &DeclareInput<msg::GnssMeasurement>(SafeModePorts(), "gnss");
    mag_ = &DeclareInput<msg::MagnetometerMeasurement>(SafeModePorts(), "magnetometer");
    sad_ = &DeclareInput<msg::SolarArrayStatus>(SafeModePorts(), "sad");
    mtb_cmd_ = &DeclareOutput<msg::MagnetorquerCommand>(SafeModePorts(), "mtb_cmd");
    sad_cmd_ = &DeclareOutput<msg::SolarArrayCommand>(SafeModePorts(), "sad_cmd");
    status_ = &DeclareOutput<msg::FswStatus>(SafeModePorts(), "status");
    const auto& g = safe_->gains();
    spdlog::info("{}: law (7) gains for T_u = {} s: k_b = {:.6f}, k_c = {:.6f}, k_p = {:.4f}, k_u = {:.3e} 1/s^2", name(),
                 c.T_u, g.k_b, g.k_c, g.k_p, g.k_u);
  }

  int64_t Step(const StepContext& ctx) override {
    fsw::SafeModeTick tick;
    tick.t = ctx.t();
    for (const auto& g : gnss_->samples()) {
      ++received_;
      if (!g.valid()) continue;
      tick.gnss_valid = true;
      tick.p_EB_E = Vector3d(g.p_EB_E().data());
      tick.v_EB_E = Vector3d(g.v_EB_E().data());
      tick.q_EB = fsw::Quat(g.q_EB()[0], g.q_EB()[1], g.q_EB()[2], g.q_EB()[3]);
    }
    for (const auto& m : mag_->samples()) {
      ++received_;
      if (!m.valid()) continue;
      tick.mag_valid = true;
      tick.b_meas_B = Vector3d(m.b_meas_B().data());
    }
    if (const auto* s = sad_->latest()) tick.panel_angle_meas = s->angle_meas();
    const fsw::SafeStage before = safe_->status().stage;
    const fsw::SafeModeCommands cmd = safe_->Step(tick);
    const fsw::SafeModeStatus& st = safe_->status();
    if (st.stage != before) {
      spdlog::info("{}: stage {} -> {} at orbit {} (e0 orbit mean {:.3f})", name(), static_cast<int>(before),
                   static_cast<int>(st.stage), st.orbit, st.e0_orbit_mean);
    }
    if (st.orbit != last_orbit_) {
      spdlog::info("{}: orbit {} begins (stage {}, e0 orbit mean {:.3f}, phi_sp {:.1f} deg)", name(), st.orbit,
                   static_cast<int>(st.stage), st.e0_orbit_mean, st.phi_sp / kDeg);
      last_orbit_ = st.orbit;
    }
    if (cmd.send_mtb) {
      msg::MagnetorquerCommand m;
      for (int i = 0; i < 3; ++i) m.m_cmd_B()[i] = cmd.m_cmd_B[i];
      m.hold(cmd.hold);
      mtb_cmd_->Write(m);
    }
    if (cmd.send_sad) {
      msg::SolarArrayCommand s;
      s.mode(cmd.sad_park ? msg::SAD_PARK : msg::SAD_GOTO);
      s.angle_cmd(cmd.panel_angle);
      sad_cmd_->Write(s);
      spdlog::info("{}: solar array {} {:.2f} deg", name(), cmd.sad_park ? "PARK" : "GOTO", cmd.panel_angle / kDeg);
    }
    msg::FswStatus s;
    s.mode(ModeOf(st.stage));
    s.stage(static_cast<uint16_t>(st.stage));
    s.orbit_number(static_cast<uint32_t>(st.orbit));
    s.measurements_received(received_);
    for (int i = 0; i < 3; ++i) {
      s.b_est_B()[i] = st.b_est_B[i];
      s.w_est_B()[i] = st.w_est_B[i];
      s.m_cmd_B()[i] = st.m_cmd_B[i];
    }
    s.e0(st.e0);
    s.e0_orbit_mean(st.e0_orbit_mean);
    s.phi_sp(st.phi_sp);
    s.panel_angle_cmd(st.gamma_cmd);
    status_->Write(s);
    return ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& m) override {
    const fsw::SafeModeStatus& st = safe_->status();
    m["stage1_end_orbit"] = st.stage1_end_orbit;
    m["panel_turn_orbit"] = st.panel_turn_orbit;
    m["damping_time_s"] = st.damping_end_time;
    m["fsw_final_stage"] = static_cast<int>(st.stage);
    m["fsw_orbits_counted"] = st.orbit;
    m["fsw_gamma_cmd_deg"] = st.gamma_cmd / kDeg;
    m["fsw_mtb_on_periods"] = st.mtb_on_periods;
    m["fsw_mtb_skipped_alignment"] = st.mtb_skipped_alignment;
    m["fsw_mtb_skipped_eclipse"] = st.mtb_skipped_eclipse;
    m["fsw_measurements_received"] = received_;
    const auto& g = safe_->gains();
    m["law_gains"] = {{"k_b", g.k_b}, {"k_c", g.k_c}, {"k_p", g.k_p}, {"k_u", g.k_u}};
  }

 private:
  std::unique_ptr<fsw::SafeMode> safe_;
  int64_t period_ns_ = 0;
  uint64_t received_ = 0;
  int last_orbit_ = 1;
  Input<msg::GnssMeasurement>* gnss_;
  Input<msg::MagnetometerMeasurement>* mag_;
  Input<msg::SolarArrayStatus>* sad_;
  Output<msg::MagnetorquerCommand>* mtb_cmd_;
  Output<msg::SolarArrayCommand>* sad_cmd_;
  Output<msg::FswStatus>* status_;
};

}  // namespace

const runtime::PortTable& SafeModePorts() {
  static const runtime::PortTable table = {
      runtime::InPort<msg::GnssMeasurement>("gnss", topics::kGnssMeas),
      runtime::InPort<msg::MagnetometerMeasurement>("magnetometer", topics::kMagnetometerMeas),
      runtime::InPort<msg::SolarArrayStatus>("sad", topics::kSadStatus),
      runtime::OutPort<msg::MagnetorquerCommand>("mtb_cmd", topics::kMtbCommand, QosKind::kCommand),
      runtime::OutPort<msg::SolarArrayCommand>("sad_cmd", topics::kSadCommand, QosKind::kCommand),
      runtime::OutPort<msg::FswStatus>("status", topics::kFswStatus, QosKind::kData, OutputRate::kEveryStep),
  };
  return table;
}

std::unique_ptr<Node> MakeSafeModeNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<SafeModeNode>(spec, scenario);
}

}  // namespace satsim::nodes
