#include "plant_node.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "satsim/nodes/registry.h"
#include "satsim/plant/constants.h"
#include "satsim/plant/kepler.h"
#include "satsim/plant/rigid_body_plant.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using plant::Vec3;

namespace {

class PlantNode final : public Node {
 public:
  PlantNode(const NodeSpec& spec, const Scenario& sc) : Node(spec.name, sc.spacecraft_id), epoch_(plant::Epoch::FromIsoUtc(sc.epoch_utc)) {
    ConfigReader r = NodeConfig(spec, sc);
    max_step_ns_ = static_cast<int64_t>(std::llround(r.Number("max_step_s", 1e-3, 86400.0, 60.0) * 1e9));
    config_.mu = constants::kEgm96_Mu;

    ConfigReader orbit = r.Child("orbit");
    const double alt_km = orbit.Number("altitude_km", 100.0, 400000.0);
    const double ecc = orbit.Number("eccentricity", 0.0, 0.99, 0.0);
    elements_.semi_major_axis = orbit.Has("semi_major_axis_km")
                                    ? orbit.Number("semi_major_axis_km", 6478.0, 500000.0) * 1e3
                                    : constants::kWgs84_Re + alt_km * 1e3;
    elements_.eccentricity = ecc;
    elements_.inclination = orbit.Number("inclination_deg", 0.0, 180.0) * constants::kDegToRad;
    elements_.raan = orbit.Number("raan_deg", -360.0, 360.0, 0.0) * constants::kDegToRad;
    elements_.arg_perigee = orbit.Number("arg_perigee_deg", -360.0, 360.0, 0.0) * constants::kDegToRad;
    elements_.true_anomaly = orbit.Number("true_anomaly_deg", -360.0, 360.0, 0.0) * constants::kDegToRad;
    orbit.Finish();

    ConfigReader att = r.Child("attitude");
    config_.J_B = Vec3(att.Vector3("inertia_diag_kgm2", 1e-6, 1e9)).asDiagonal();
    const auto q = att.Has("q_NB") ? att.Numbers("q_NB", 4, -1.0, 1.0) : std::vector<double>{1, 0, 0, 0};
    q_NB0_ = plant::Quat(q[0], q[1], q[2], q[3]);
    if (std::abs(q_NB0_.norm() - 1.0) > 1e-6) att.Fail("q_NB", "must be a unit quaternion (scalar first)");
    w_NB_B0_ = att.Vector3("w_NB_B_degps", -360.0, 360.0, Vec3::Zero()) * constants::kDegToRad;
    att.Finish();

    ConfigReader forces = r.OptionalChild("models");
    config_.j2 = forces.Bool("j2", false);
    config_.gravity_gradient = forces.Bool("gravity_gradient", false);
    config_.magnetic_torque = forces.Bool("magnetic_torque", true);
    forces.Finish();

    ConfigReader tol = r.OptionalChild("integrator");
    config_.rel_tol = tol.Number("rel_tol", 1e-14, 1e-3, 1e-11);
    config_.abs_tol_position = tol.Number("abs_tol_position_m", 1e-9, 1e3, 1e-4);
    tol.Finish();
    write_truth_ = r.Bool("write_truth_csv", true);
    r.Finish();

    mtb_ = &DeclareInput<msg::MagnetorquerActuation>("mtb", topics::kMtbActuation);
    truth_out_ = &DeclareOutput<msg::PlantTruth>("truth", topics::kPlantTruth, QosKind::kData, OutputRate::kEveryStep);
    env_out_ = &DeclareOutput<msg::Environment>("environment", topics::kEnvironment, QosKind::kData,
                                               OutputRate::kEveryStep);
  }

  ~PlantNode() override {
    if (truth_csv_) std::fclose(truth_csv_);
  }

  void Initialize(const InitContext& init) override {
    const plant::CartesianState s = plant::ElementsToCartesian(elements_, config_.mu);
    plant_ = std::make_unique<plant::RigidBodyPlant>(config_, epoch_, plant::RigidBodyState{s.p_N, s.v_N, q_NB0_, w_NB_B0_});
    h0_ = plant_->AngularMomentumN();
    e0_ = plant_->RotationalEnergy();
    if (write_truth_ && !init.out_dir.empty()) {
      const std::string path = init.out_dir + "/truth.csv";
      truth_csv_ = std::fopen(path.c_str(), "w");
      if (!truth_csv_) throw std::runtime_error("cannot write " + path);
      std::fprintf(truth_csv_, "step,t_ns,p_x,p_y,p_z,v_x,v_y,v_z,q_w,q_x,q_y,q_z,w_x,w_y,w_z\n");
    }
  }

  int64_t Step(const StepContext& ctx) override {
    // Actuation written at earlier steps: the latest sample holds until the next one.
    for (const auto& a : mtb_->samples()) {
      const Vec3 m(a.m_B()[0], a.m_B()[1], a.m_B()[2]);
      if (!m.allFinite()) {
        throw std::invalid_argument("magnetorquer actuation from '" + a.header().source_node().to_string() +
                                    "' is not finite: rejected");
      }
      m_B_ = m;
    }
    plant_->AdvanceTo(ctx.t_ns, m_B_);
    const plant::RigidBodyState& s = plant_->state();
    const plant::RigidBodyEnvironment env = plant_->EnvironmentNow();

    msg::PlantTruth t;
    for (int i = 0; i < 3; ++i) {
      t.p_NB_N()[i] = s.p_NB_N[i];
      t.v_NB_N()[i] = s.v_NB_N[i];
      t.w_NB_B()[i] = s.w_NB_B[i];
    }
    plant::QuatToArray(s.q_NB, t.q_NB().data());
    t.mass(config_.mass);
    const Vec3 h = plant_->AngularMomentumN();
    for (int i = 0; i < 3; ++i) t.h_total_N()[i] = h[i];
    t.kinetic_energy_rot(plant_->RotationalEnergy());
    truth_out_->Write(t);

    msg::Environment e;
    for (int i = 0; i < 3; ++i) {
      e.b_N()[i] = env.b_N[i];
      e.b_B()[i] = env.b_B[i];
      e.torque_gg_B()[i] = env.torque_gg_B[i];
    }
    e.gmst(env.gmst);
    e.sunlit_fraction(1.0);
    env_out_->Write(e);

    if (truth_csv_) {
      std::fprintf(truth_csv_, "%llu,%lld", static_cast<unsigned long long>(ctx.step), static_cast<long long>(ctx.t_ns));
      for (int i = 0; i < 3; ++i) std::fprintf(truth_csv_, ",%.17g", s.p_NB_N[i]);
      for (int i = 0; i < 3; ++i) std::fprintf(truth_csv_, ",%.17g", s.v_NB_N[i]);
      std::fprintf(truth_csv_, ",%.17g,%.17g,%.17g,%.17g", s.q_NB.w(), s.q_NB.x(), s.q_NB.y(), s.q_NB.z());
      for (int i = 0; i < 3; ++i) std::fprintf(truth_csv_, ",%.17g", s.w_NB_B[i]);
      std::fputc('\n', truth_csv_);
    }
    return ctx.t_ns + max_step_ns_;
  }

  void Finalize(nlohmann::json& m) override {
    if (truth_csv_) {
      std::fclose(truth_csv_);
      truth_csv_ = nullptr;
    }
    if (!plant_) return;
    m["angular_momentum_rel_drift"] = (plant_->AngularMomentumN() - h0_).norm() / std::max(h0_.norm(), 1e-300);
    m["rotational_energy_rel_drift"] = std::abs(plant_->RotationalEnergy() - e0_) / std::max(e0_, 1e-300);
    m["final_altitude_km"] = (plant_->state().p_NB_N.norm() - constants::kWgs84_Re) * 1e-3;
    m["final_rate_degps"] = plant_->state().w_NB_B.norm() / constants::kDegToRad;
    m["plant_rhs_evaluations"] = plant_->rhs_evaluations();
  }

 private:
  plant::Epoch epoch_;
  plant::RigidBodyPlantConfig config_;
  plant::OrbitalElements elements_{};
  plant::Quat q_NB0_;
  Vec3 w_NB_B0_;
  int64_t max_step_ns_;
  bool write_truth_ = true;
  std::unique_ptr<plant::RigidBodyPlant> plant_;
  Vec3 m_B_ = Vec3::Zero();
  Vec3 h0_;
  double e0_ = 0;
  std::FILE* truth_csv_ = nullptr;
  Input<msg::MagnetorquerActuation>* mtb_;
  Output<msg::PlantTruth>* truth_out_;
  Output<msg::Environment>* env_out_;
};

}  // namespace

std::unique_ptr<Node> MakePlantNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<PlantNode>(spec, scenario);
}

}  // namespace satsim::nodes
