// CMG slew flight software node (paper 001): attitude sensor, GNSS and CMG status in, gimbal-rate commands
// out. The controller is fsw/cmg_slew_controller.h (hold, eigen-axis slew, hold the target; steering and
// the optimal configuration of fsw/cmg_steering.h); this node only reads its ports into it and writes what
// it returns. It never reads plant truth.
#include <spdlog/spdlog.h>

#include <cmath>

#include "cmg_slew_nodes.h"
#include "satsim/fsw/cmg_slew_controller.h"
#include "satsim/nodes/registry.h"
#include "satsim/astro/constants.h"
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
  CmgSlewNode(const NodeSpec& spec, const Scenario& sc) : Node(spec.name, spec.spacecraft_id) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = static_cast<int64_t>(std::llround(r.Number("period_s", 1e-3, 10.0, 0.05) * 1e9));
    fsw::CmgSlewConfig c;
    c.J = Vector3d(r.Vector3("inertia_diag_kgm2", 1e-6, 1e9)).asDiagonal();
    c.h0 = r.Number("h0_Nms", 1e-6, 1e5);
    const auto q = r.Numbers("target_q_LB", 4, -1.0, 1.0);
    c.target_q_LB = Quat(q[0], q[1], q[2], q[3]);
    if (std::abs(c.target_q_LB.norm() - 1) > 1e-3) r.Fail("target_q_LB", "must be a unit quaternion (scalar first)");
    c.target_q_LB.normalize();
    c.slew_start = r.Number("slew_start_s", 0.0, 1e9, 1.0);
    c.slew_duration = r.Number("slew_duration_s", 0.1, 1e5, 10.0);
    c.limits.max_rate = r.Number("max_slew_rate_degps", 0.01, 100.0, 6.0) * kDeg;
    c.limits.max_accel = r.Number("max_slew_accel_degps2", 0.01, 1000.0, 3.0) * kDeg;
    c.gains.bandwidth = r.Number("bandwidth_radps", 0.01, 100.0, 1.5);
    c.gains.damping = r.Number("damping", 0.05, 5.0, 0.9);
    const std::string law = r.Choice("steering", {"null_motion", "pseudo_inverse", "singularity_robust"}, "null_motion");
    c.steer.law = law == "pseudo_inverse"       ? fsw::SteeringLaw::kPseudoInverse
                  : law == "singularity_robust" ? fsw::SteeringLaw::kSingularityRobust
                                                : fsw::SteeringLaw::kNullMotion;
    c.steer.k_null = r.Number("k_null_per_s", 0.0, 100.0, 1.0);
    c.steer.max_rate = r.Number("max_gimbal_rate_degps", 0.1, 1e4, 60.0) * kDeg;
    c.steer.singular_threshold = r.Number("singular_threshold", 0.0, 1.0, 1e-3);
    c.scan_step = r.Number("optimizer_step", 1e-4, 1.0, 0.01);
    r.Finish();
    controller_ = std::make_unique<fsw::CmgSlewController>(c, astro::Epoch::FromIsoUtc(sc.epoch_utc));
    att_ = &DeclareInput<msg::AttitudeMeasurement>(CmgSlewPorts(), "attitude");
    gnss_ = &DeclareInput<msg::GnssMeasurement>(CmgSlewPorts(), "gnss");
    cmg_ = &DeclareInput<msg::CmgStatus>(CmgSlewPorts(), "cmg");
    cmd_ = &DeclareOutput<msg::CmgCommand>(CmgSlewPorts(), "cmg_cmd");
    status_ = &DeclareOutput<msg::FswStatus>(CmgSlewPorts(), "status");
  }

  int64_t Step(const StepContext& ctx) override {
    for (const auto& g : gnss_->samples()) {
      if (g.valid()) controller_->OnGnssFix(g.fix_time_ns(), Vector3d(g.p_EB_E().data()), Vector3d(g.v_EB_E().data()));
    }
    for (const auto& a : att_->samples()) {
      if (a.valid()) controller_->OnAttitude(Quat(a.q_NB()[0], a.q_NB()[1], a.q_NB()[2], a.q_NB()[3]), Vector3d(a.w_NB_B().data()));
    }
    if (const auto* c = cmg_->latest(); c && c->gimbal_angle_meas().size() == 4) {
      fsw::Gimbals alpha;
      for (int i = 0; i < 4; ++i) alpha[i] = c->gimbal_angle_meas()[i];
      controller_->OnGimbals(alpha);
    }
    const fsw::CmgSlewController::Command u = controller_->Step(ctx.t());
    if (controller_->planned_now()) LogPlan();
    msg::FswStatus st;
    st.mode(msg::FSW_STANDBY);
    if (u.active) {
      msg::CmgCommand c;
      c.gimbal_rate_cmd(std::vector<double>(u.gimbal_rate.data(), u.gimbal_rate.data() + 4));
      cmd_->Write(c);
      st.mode(u.slewing ? msg::FSW_CMG_SLEW : msg::FSW_CMG_HOLD);
      for (int i = 0; i < 3; ++i) st.w_est_B()[i] = u.w_est_B[i];
      st.e0(u.e0);
    }
    status_->Write(st);
    return ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& m) override {
    const auto& slew = controller_->slew();
    m["delta0"] = controller_->optimum().delta0;
    m["psi0"] = controller_->optimum().psi0;
    m["fsw_slew_duration_s"] = slew.duration();
    m["fsw_slew_stretched"] = slew.stretched();
    m["fsw_slew_angle_deg"] = slew.angle() / kDeg;
    m["fsw_singular_steps"] = controller_->singular_steps();
    m["fsw_rate_limited_steps"] = controller_->limited_steps();
  }

 private:
  void LogPlan() const {
    const auto& slew = controller_->slew();
    const auto& opt = controller_->optimum();
    spdlog::info("{}: slew {:.2f} deg about ({:.3f}, {:.3f}, {:.3f}) in {:.2f} s{}; optimal configuration Delta0 = {:.4f}, "
                 "Psi0 = {:.4f} ({} evaluations)",
                 name(), slew.angle() / kDeg, slew.axis().x(), slew.axis().y(), slew.axis().z(), slew.duration(),
                 slew.stretched() ? " (stretched to the limits)" : "", opt.delta0, opt.psi0, opt.evaluations);
  }

  int64_t period_ns_;
  std::unique_ptr<fsw::CmgSlewController> controller_;
  Input<msg::AttitudeMeasurement>* att_;
  Input<msg::GnssMeasurement>* gnss_;
  Input<msg::CmgStatus>* cmg_;
  Output<msg::CmgCommand>* cmd_;
  Output<msg::FswStatus>* status_;
};

}  // namespace

const runtime::PortTable& CmgSlewPorts() {
  static const runtime::PortTable table = {
      runtime::InPort<msg::AttitudeMeasurement>("attitude", topics::kAttitudeMeas),
      runtime::InPort<msg::GnssMeasurement>("gnss", topics::kGnssMeas),
      runtime::InPort<msg::CmgStatus>("cmg", topics::kCmgStatus),
      runtime::OutPort<msg::CmgCommand>("cmg_cmd", topics::kCmgCommand, QosKind::kCommand),
      runtime::OutPort<msg::FswStatus>("status", topics::kFswStatus, QosKind::kData, OutputRate::kEveryStep),
  };
  return table;
}

std::unique_ptr<Node> MakeCmgSlewNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<CmgSlewNode>(spec, scenario);
}

}  // namespace satsim::nodes
