// CMG slew flight software (paper 001): attitude sensor, GNSS and CMG status in, gimbal-rate commands out.
// Before the slew it holds the attitude it starts in (relative to the orbital frame L), then follows an
// eigen-axis slew to the target, then holds the target. The steering law and its optimal configuration
// are those of fsw/cmg_steering.h. It never reads plant truth.
#include <spdlog/spdlog.h>

#include <cmath>

#include "cmg_slew_nodes.h"
#include "satsim/fsw/cmg_steering.h"
#include "satsim/fsw/slew_guidance.h"
#include "satsim/nodes/registry.h"
#include "satsim/astro/constants.h"
#include "satsim/astro/frames.h"
#include "satsim/astro/epoch.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using Eigen::Vector3d;
using fsw::Quat;

namespace {

using constants::kDeg;

class CmgSlewNode final : public Node {
 public:
  CmgSlewNode(const NodeSpec& spec, const Scenario& sc) : Node(spec.name, sc.spacecraft_id), epoch_(astro::Epoch::FromIsoUtc(sc.epoch_utc)) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = static_cast<int64_t>(std::llround(r.Number("period_s", 1e-3, 10.0, 0.05) * 1e9));
    J_ = Vector3d(r.Vector3("inertia_diag_kgm2", 1e-6, 1e9)).asDiagonal();
    h0_ = r.Number("h0_Nms", 1e-6, 1e5);
    const auto q = r.Numbers("target_q_LB", 4, -1.0, 1.0);
    target_q_LB_ = Quat(q[0], q[1], q[2], q[3]);
    if (std::abs(target_q_LB_.norm() - 1) > 1e-3) r.Fail("target_q_LB", "must be a unit quaternion (scalar first)");
    target_q_LB_.normalize();
    slew_start_ = r.Number("slew_start_s", 0.0, 1e9, 1.0);
    slew_duration_ = r.Number("slew_duration_s", 0.1, 1e5, 10.0);
    limits_.max_rate = r.Number("max_slew_rate_degps", 0.01, 100.0, 6.0) * kDeg;
    limits_.max_accel = r.Number("max_slew_accel_degps2", 0.01, 1000.0, 3.0) * kDeg;
    gains_.bandwidth = r.Number("bandwidth_radps", 0.01, 100.0, 1.5);
    gains_.damping = r.Number("damping", 0.05, 5.0, 0.9);
    const std::string law = r.Choice("steering", {"null_motion", "pseudo_inverse", "singularity_robust"}, "null_motion");
    steer_.law = law == "pseudo_inverse"       ? fsw::SteeringLaw::kPseudoInverse
                 : law == "singularity_robust" ? fsw::SteeringLaw::kSingularityRobust
                                               : fsw::SteeringLaw::kNullMotion;
    steer_.k_null = r.Number("k_null_per_s", 0.0, 100.0, 1.0);
    steer_.max_rate = r.Number("max_gimbal_rate_degps", 0.1, 1e4, 60.0) * kDeg;
    steer_.singular_threshold = r.Number("singular_threshold", 0.0, 1.0, 1e-3);
    scan_step_ = r.Number("optimizer_step", 1e-4, 1.0, 0.01);
    r.Finish();
    att_ = &DeclareInput<msg::AttitudeMeasurement>("attitude", topics::kAttitudeMeas);
    gnss_ = &DeclareInput<msg::GnssMeasurement>("gnss", topics::kGnssMeas);
    cmg_ = &DeclareInput<msg::CmgStatus>("cmg", topics::kCmgStatus);
    cmd_ = &DeclareOutput<msg::CmgCommand>("cmg_cmd", topics::kCmgCommand, QosKind::kCommand);
    status_ = &DeclareOutput<msg::FswStatus>("status", topics::kFswStatus, QosKind::kData, OutputRate::kEveryStep);
  }

  int64_t Step(const StepContext& ctx) override {
    const double t = ctx.t();
    for (const auto& g : gnss_->samples()) {
      if (!g.valid()) continue;
      const auto pv = astro::EarthFixedToInertial(epoch_.Gmst(g.fix_time_ns()), Vector3d(g.p_EB_E().data()),
                                                  Vector3d(g.v_EB_E().data()));
      p_N_ = pv.p_NB_N;
      v_N_ = pv.v_NB_N;
      t_fix_ = g.fix_time_ns() * 1e-9;
      have_orbit_ = true;
    }
    for (const auto& a : att_->samples()) {
      if (!a.valid()) continue;
      q_NB_ = Quat(a.q_NB()[0], a.q_NB()[1], a.q_NB()[2], a.q_NB()[3]);
      w_NB_B_ = Vector3d(a.w_NB_B().data());
      have_att_ = true;
    }
    if (const auto* c = cmg_->latest(); c && c->gimbal_angle_meas().size() == 4) {
      for (int i = 0; i < 4; ++i) alpha_[i] = c->gimbal_angle_meas()[i];
      have_cmg_ = true;
    }
    msg::FswStatus st;
    st.mode(msg::FSW_STANDBY);
    if (have_orbit_ && have_att_ && have_cmg_) {
      // The orbital frame now: the last fix carried forward (central gravity over < 1 s).
      const double dt = t - t_fix_, r = p_N_.norm();
      const Vector3d a_N = -constants::kEgm96_Mu / (r * r * r) * p_N_;
      Vector3d w_NL_L;
      const Quat q_NL = fsw::OrbitalFrameL(p_N_ + v_N_ * dt + 0.5 * a_N * dt * dt, v_N_ + a_N * dt, &w_NL_L);
      const fsw::CmgGeometry geo = fsw::CmgGeometry::FromAngles(alpha_);
      const Vector3d H_B = h0_ * geo.H();
      if (!planned_) Plan(q_NL, H_B, w_NL_L, t);
      const fsw::SlewReference ref = t < slew_start_ ? hold_ : slew_.At(t);
      const fsw::TrackingState ts = fsw::TrackingTorque(J_, q_NB_, w_NB_B_, H_B, q_NL, w_NL_L, ref, gains_);
      const fsw::SteeringResult u = fsw::Steer(alpha_, ts.M, h0_, steer_);
      if (u.singular_case != 0) ++singular_steps_;
      if (u.limited) ++limited_steps_;
      msg::CmgCommand c;
      c.gimbal_rate_cmd(std::vector<double>(u.u.data(), u.u.data() + 4));
      cmd_->Write(c);
      st.mode(t < slew_start_ + slew_.duration() ? msg::FSW_CMG_SLEW : msg::FSW_CMG_HOLD);
      for (int i = 0; i < 3; ++i) st.w_est_B()[i] = w_NB_B_[i];
      st.e0(std::cos(ts.error.norm() / 2));
    }
    status_->Write(st);
    return ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& m) override {
    m["delta0"] = opt_.delta0;
    m["psi0"] = opt_.psi0;
    m["fsw_slew_duration_s"] = slew_.duration();
    m["fsw_slew_stretched"] = slew_.stretched();
    m["fsw_slew_angle_deg"] = slew_.angle() / kDeg;
    m["fsw_singular_steps"] = singular_steps_;
    m["fsw_rate_limited_steps"] = limited_steps_;
  }

 private:
  // At the first step with data: the hold reference, the slew, and the optimal configuration for the
  // CMG momentum expected at the end of the slew (total momentum kept, the body at rest in L).
  void Plan(const Quat& q_NL, const Vector3d& H_B, const Vector3d& w_NL_L, double t) {
    const Quat q_LB0 = (q_NL.conjugate() * q_NB_).normalized();
    hold_.q_LR = q_LB0;
    slew_ = fsw::EigenAxisSlew(q_LB0, target_q_LB_, std::max(t, slew_start_), slew_duration_, limits_);
    const Vector3d h_N = q_NB_ * (J_ * w_NB_B_ + H_B);
    const Quat q_NB_end = q_NL * target_q_LB_;
    const Vector3d w_end_B = target_q_LB_.conjugate() * w_NL_L;
    const Vector3d H_end_B = q_NB_end.conjugate() * h_N - J_ * w_end_B;
    opt_ = fsw::OptimizeDelta(H_end_B / h0_, scan_step_, 1e-9, fsw::CmgGeometry::FromAngles(alpha_).Delta());
    steer_.delta0 = opt_.delta0;
    planned_ = true;
    spdlog::info("{}: slew {:.2f} deg about ({:.3f}, {:.3f}, {:.3f}) in {:.2f} s{}; optimal configuration Delta0 = {:.4f}, "
                 "Psi0 = {:.4f} ({} evaluations)",
                 name(), slew_.angle() / kDeg, slew_.axis().x(), slew_.axis().y(), slew_.axis().z(), slew_.duration(),
                 slew_.stretched() ? " (stretched to the limits)" : "", opt_.delta0, opt_.psi0, opt_.evaluations);
  }

  astro::Epoch epoch_;
  int64_t period_ns_;
  Eigen::Matrix3d J_;
  double h0_ = 5;
  Quat target_q_LB_;
  double slew_start_ = 1, slew_duration_ = 10, scan_step_ = 0.01;
  fsw::SlewLimits limits_;
  fsw::TrackingGains gains_;
  fsw::SteeringConfig steer_;
  fsw::OptimalConfiguration opt_;
  fsw::EigenAxisSlew slew_;
  fsw::SlewReference hold_;
  bool planned_ = false, have_orbit_ = false, have_att_ = false, have_cmg_ = false;
  Vector3d p_N_ = Vector3d::Zero(), v_N_ = Vector3d::Zero(), w_NB_B_ = Vector3d::Zero();
  double t_fix_ = 0;
  Quat q_NB_ = Quat::Identity();
  fsw::Gimbals alpha_ = fsw::Gimbals::Zero();
  uint64_t singular_steps_ = 0, limited_steps_ = 0;
  Input<msg::AttitudeMeasurement>* att_;
  Input<msg::GnssMeasurement>* gnss_;
  Input<msg::CmgStatus>* cmg_;
  Output<msg::CmgCommand>* cmd_;
  Output<msg::FswStatus>* status_;
};

}  // namespace

std::unique_ptr<Node> MakeCmgSlewNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<CmgSlewNode>(spec, scenario);
}

}  // namespace satsim::nodes
