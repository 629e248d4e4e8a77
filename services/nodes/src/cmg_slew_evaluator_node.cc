// Truth-side evaluation of a CMG slew (paper 001): the attitude relative to the orbital frame L, the
// error to the target, the rate relative to L, Delta and Psi of the true gimbal angles, the gimbal rates.
// slew_time_s: from the slew start to the moment after which the error stays below settle_arcmin and
// the rate relative to L below settle_rate_degps. Writes DIR/cmg_slew.csv.
#include <cmath>
#include <cstdio>

#include "cmg_slew_nodes.h"
#include "satsim/fsw/cmg_steering.h"
#include "satsim/fsw/slew_guidance.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/files.h"
#include "satsim/astro/constants.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using Eigen::Vector3d;
using fsw::Quat;

namespace {

using constants::kDeg;

class CmgSlewEvaluatorNode final : public Node {
 public:
  CmgSlewEvaluatorNode(const NodeSpec& spec, const Scenario& sc) : Node(spec.name, spec.spacecraft_id) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = static_cast<int64_t>(std::llround(r.Number("period_s", 1e-3, 10.0, 0.05) * 1e9));
    const auto q = r.Numbers("target_q_LB", 4, -1.0, 1.0);
    target_ = Quat(q[0], q[1], q[2], q[3]).normalized();
    slew_start_ = r.Number("slew_start_s", 0.0, 1e9, 1.0);
    settle_arcmin_ = r.Number("settle_arcmin", 1e-3, 1e3, 1.0);
    settle_rate_ = r.Number("settle_rate_degps", 1e-5, 10.0, 0.01) * kDeg;
    r.Finish();
    truth_ = &DeclareInput<msg::PlantTruth>(CmgSlewEvaluatorPorts(), "truth");
  }

  void Initialize(const InitContext& init) override {
    if (init.out_dir.empty()) return;
    const std::string path = init.out_dir + "/cmg_slew.csv";
    csv_ = runtime::OutputFile(path);
    csv_.Printf("t_s,q0,q1,q2,q3,error_arcmin,rate_LB_degps,delta,psi,a1_deg,a2_deg,a3_deg,a4_deg,u1_degps,u2_degps,"
                       "u3_degps,u4_degps\n");
  }

  int64_t Step(const StepContext& ctx) override {
    const msg::PlantTruth* t = truth_->latest();
    if (!t || t->header().sim_time_ns() != ctx.t_ns) throw std::runtime_error("no plant truth for this step");
    if (t->gimbal_angle().size() != 4) throw std::runtime_error("the plant has no four CMGs");
    Vector3d w_NL_L;
    const Quat q_NL = fsw::OrbitalFrameL(Vector3d(t->p_NB_N().data()), Vector3d(t->v_NB_N().data()), &w_NL_L);
    const Quat q_NB(t->q_NB()[0], t->q_NB()[1], t->q_NB()[2], t->q_NB()[3]);
    Quat q_LB = (q_NL.conjugate() * q_NB).normalized();
    if (q_LB.w() < 0) q_LB.coeffs() = -q_LB.coeffs();
    const Vector3d w_LB_B = Vector3d(t->w_NB_B().data()) - q_LB.conjugate() * w_NL_L;
    const double err = q_LB.angularDistance(target_) / kDeg * 60.0;
    fsw::Gimbals a;
    for (int i = 0; i < 4; ++i) a[i] = t->gimbal_angle()[i];
    const fsw::CmgGeometry g = fsw::CmgGeometry::FromAngles(a);
    fsw::Gimbals u = fsw::Gimbals::Zero();
    for (size_t i = 0; i < 4 && i < t->gimbal_rate().size(); ++i) u[i] = t->gimbal_rate()[i];
    min_psi_ = std::min(min_psi_, g.Psi());
    if (ctx.t() >= slew_start_) min_psi_slew_ = std::min(min_psi_slew_, g.Psi());
    max_rate_ = std::max(max_rate_, u.cwiseAbs().maxCoeff());
    max_body_rate_ = std::max(max_body_rate_, w_LB_B.norm());
    const bool settled = err <= settle_arcmin_ && w_LB_B.norm() <= settle_rate_;
    if (!settled || ctx.t() < slew_start_) settled_since_ = -1;
    else if (settled_since_ < 0) settled_since_ = ctx.t();
    final_q_ = q_LB;
    final_err_ = err;
    final_rate_ = w_LB_B.norm();
    final_delta_ = g.Delta();
    final_psi_ = g.Psi();
    if (csv_.is_open()) {
      csv_.Printf("%.3f,%.8f,%.8f,%.8f,%.8f,%.5f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n", ctx.t(),
                   q_LB.w(), q_LB.x(), q_LB.y(), q_LB.z(), err, w_LB_B.norm() / kDeg, g.Delta(), g.Psi(), a[0] / kDeg,
                   a[1] / kDeg, a[2] / kDeg, a[3] / kDeg, u[0] / kDeg, u[1] / kDeg, u[2] / kDeg, u[3] / kDeg);
    }
    return ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& m) override {
    csv_.Close();
    m["final_q"] = {final_q_.w(), final_q_.x(), final_q_.y(), final_q_.z()};
    m["final_error_arcmin"] = final_err_;
    m["final_rate_degps"] = final_rate_ / kDeg;
    m["final_delta"] = final_delta_;
    m["final_psi"] = final_psi_;
    m["min_psi"] = min_psi_;
    m["min_psi_from_slew_start"] = min_psi_slew_;
    m["max_gimbal_rate_degps"] = max_rate_ / kDeg;
    m["max_body_rate_degps"] = max_body_rate_ / kDeg;
    m["slew_time_s"] = settled_since_ >= 0 ? settled_since_ - slew_start_ : -1.0;
  }

 private:
  int64_t period_ns_;
  Quat target_, final_q_ = Quat::Identity();
  double slew_start_ = 1, settle_arcmin_ = 1, settle_rate_ = 0;
  double min_psi_ = 1e9, min_psi_slew_ = 1e9, max_rate_ = 0, max_body_rate_ = 0, final_err_ = 0, final_rate_ = 0, final_delta_ = 0, final_psi_ = 0;
  double settled_since_ = -1;
  runtime::OutputFile csv_;
  Input<msg::PlantTruth>* truth_;
};

}  // namespace

const runtime::PortTable& CmgSlewEvaluatorPorts() {
  static const runtime::PortTable table = {
      runtime::InPort<msg::PlantTruth>("truth", topics::kPlantTruth),
  };
  return table;
}

std::unique_ptr<Node> MakeCmgSlewEvaluatorNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<CmgSlewEvaluatorNode>(spec, scenario);
}

}  // namespace satsim::nodes
