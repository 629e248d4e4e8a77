// Truth-side evaluation of the safe mode (paper 000): what the paper plots and what the reference test
// checks, computed from plant truth, never from the FSW's estimates:
//   phi_sp = angle(n^p, s), n^p = q_NB (-sin g, cos g, 0), per orbit (orbits from the plant's
//   ascending-node events, orbit 1 from the start) its mean and maximum; alpha_2 (inclination of n^p to
//   the equator plane) and alpha_1 (its longitude from N's x axis); M^m = L x B and M^g; the dipole L;
//   sunlit_only_violations = steps at which a non-zero dipole is held while the spacecraft is not fully
//   sunlit, outside rate damping (stage 0, when the paper uses the magnetorquers all round the orbit).
// Writes DIR/safe_mode.csv (one row per step) for the plots.
#include <cmath>
#include <cstdio>

#include "safe_mode_nodes.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/csv_line.h"
#include "satsim/runtime/files.h"
#include "satsim/astro/constants.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using Eigen::Vector3d;

namespace {

using constants::kDeg;

class SafeModeEvaluatorNode final : public Node {
 public:
  SafeModeEvaluatorNode(const NodeSpec& spec, const Scenario& sc) : Node(spec.name, spec.spacecraft_id) {
    ConfigReader r = NodeConfig(spec, sc);
    period_ns_ = static_cast<int64_t>(std::llround(r.Number("period_s", 1e-3, 3600.0, 1.0) * 1e9));
    settle_from_orbit_ = static_cast<int>(r.Integer("steady_from_orbit", 1, 1000, 8));
    r.Finish();
    truth_ = &DeclareInput<msg::PlantTruth>(SafeModeEvaluatorPorts(), "truth");
    env_ = &DeclareInput<msg::Environment>(SafeModeEvaluatorPorts(), "environment");
    events_ = &DeclareInput<msg::OrbitEvent>(SafeModeEvaluatorPorts(), "events");
    mtb_ = &DeclareInput<msg::MagnetorquerActuation>(SafeModeEvaluatorPorts(), "mtb");
    fsw_ = &DeclareInput<msg::FswStatus>(SafeModeEvaluatorPorts(), "fsw");
  }

  void Initialize(const InitContext& init) override {
    if (init.out_dir.empty()) return;
    const std::string path = init.out_dir + "/safe_mode.csv";
    csv_ = runtime::OutputFile(path);
    csv_.Printf(
                 "t_s,orbit,stage,phi_sp_deg,alpha1_deg,alpha2_deg,gamma_deg,Mm_x,Mm_y,Mm_z,Mg_x,Mg_y,Mg_z,L_x,L_y,L_z,"
                 "sunlit_fraction,e0,w_deg_s\n");
  }

  int64_t Step(const StepContext& ctx) override {
    for (const auto& e : events_->samples()) {
      if (e.kind() == msg::EVENT_ASCENDING_NODE) CloseOrbit();
    }
    for (const auto& f : fsw_->samples()) stage_ = f.stage(), e0_ = f.e0();
    const msg::PlantTruth* t = truth_->latest();
    const msg::Environment* env = env_->latest();
    if (!t || !env || t->header().sim_time_ns() != ctx.t_ns) throw std::runtime_error("no plant truth for this step");
    for (const auto& a : mtb_->samples()) L_ = Vector3d(a.m_B().data());   // held until the next sample
    const Vector3d& L = L_;
    const Eigen::Quaterniond q_NB(t->q_NB()[0], t->q_NB()[1], t->q_NB()[2], t->q_NB()[3]);
    const double g = t->panel_angle();
    const Vector3d np_N = q_NB * Vector3d(-std::sin(g), std::cos(g), 0);
    const Vector3d s_N(env->u_sun_N().data());
    const double phi = std::acos(std::clamp(np_N.dot(s_N), -1.0, 1.0)) / kDeg;
    const double alpha2 = std::asin(std::clamp(np_N.z(), -1.0, 1.0)) / kDeg;
    const double alpha1 = std::atan2(np_N.y(), np_N.x()) / kDeg;
    const Vector3d B_B(env->b_B().data());
    const Vector3d Mm = L.cross(B_B), Mg(env->torque_gg_B().data());
    if (L.norm() > 0 && env->sunlit_fraction() < 1.0 && stage_ > 0) ++violations_;
    sum_phi_ += phi;
    max_phi_ = std::max(max_phi_, phi);
    ++n_phi_;
    gamma_deg_ = g / kDeg;
    const Vector3d w(t->w_NB_B().data());
    if (csv_.is_open()) {
      // %.3f,%d,%d,%.6f x4,%.6e x6,%.5f x3,%.4f,%.6f,%.6e (runtime::CsvLine: what printf would write, faster)
      line_.Fixed(ctx.t(), 3).Int(orbit_).Int(stage_);
      for (const double v : {phi, alpha1, alpha2, gamma_deg_}) line_.Fixed(v, 6);
      for (const double v : {Mm.x(), Mm.y(), Mm.z(), Mg.x(), Mg.y(), Mg.z()}) line_.Scientific(v, 6);
      for (const double v : {L.x(), L.y(), L.z()}) line_.Fixed(v, 5);
      line_.Fixed(env->sunlit_fraction(), 4).Fixed(e0_, 6).Scientific(w.norm() / kDeg, 6);
      csv_.Write(line_.End());
    }
    return ctx.t_ns + period_ns_;
  }

  void Finalize(nlohmann::json& m) override {
    CloseOrbit();
    csv_.Close();
    m["phi_sp_deg_orbit_mean"] = means_;
    m["phi_sp_deg_orbit_max"] = maxes_;
    m["gamma_deg"] = gamma_deg_;
    m["sunlit_only_violations"] = violations_;
    double steady_max = 0, steady_mean = 0;
    int n = 0;
    for (size_t i = settle_from_orbit_ - 1; i < means_.size(); ++i) {
      steady_max = std::max(steady_max, maxes_[i]);
      steady_mean += means_[i];
      ++n;
    }
    m["phi_sp_deg_steady_mean"] = n ? steady_mean / n : -1.0;
    m["phi_sp_deg_steady_max"] = n ? steady_max : -1.0;
  }

 private:
  void CloseOrbit() {
    if (n_phi_ == 0) return;
    means_.push_back(sum_phi_ / n_phi_);
    maxes_.push_back(max_phi_);
    sum_phi_ = max_phi_ = 0;
    n_phi_ = 0;
    ++orbit_;
  }

  int64_t period_ns_ = 0;
  int settle_from_orbit_ = 8;
  int orbit_ = 1, stage_ = 0;
  double e0_ = 0;
  double sum_phi_ = 0, max_phi_ = 0, gamma_deg_ = 0;
  uint64_t n_phi_ = 0, violations_ = 0;
  Vector3d L_ = Vector3d::Zero();
  std::vector<double> means_, maxes_;
  runtime::OutputFile csv_;
  runtime::CsvLine line_;
  Input<msg::PlantTruth>* truth_;
  Input<msg::Environment>* env_;
  Input<msg::OrbitEvent>* events_;
  Input<msg::MagnetorquerActuation>* mtb_;
  Input<msg::FswStatus>* fsw_;
};

}  // namespace

const runtime::PortTable& SafeModeEvaluatorPorts() {
  static const runtime::PortTable table = {
      runtime::InPort<msg::PlantTruth>("truth", topics::kPlantTruth),
      runtime::InPort<msg::Environment>("environment", topics::kEnvironment),
      runtime::InPort<msg::OrbitEvent>("events", topics::kOrbitEvent),
      runtime::InPort<msg::MagnetorquerActuation>("mtb", topics::kMtbActuation),
      runtime::InPort<msg::FswStatus>("fsw", topics::kFswStatus),
  };
  return table;
}

std::unique_ptr<Node> MakeSafeModeEvaluatorNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<SafeModeEvaluatorNode>(spec, scenario);
}

}  // namespace satsim::nodes
