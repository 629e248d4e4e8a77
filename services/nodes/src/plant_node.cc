#include "plant_node.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "satsim/nodes/registry.h"
#include "satsim/runtime/csv_line.h"
#include "satsim/runtime/files.h"
#include "satsim/astro/constants.h"
#include "satsim/astro/ephemeris.h"
#include "satsim/astro/kepler.h"
#include "satsim/plant/spacecraft_plant.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using astro::Vec3;

astro::OrbitalElements ReadOrbitElements(const ConfigReader& orbit) {
  astro::OrbitalElements el{};
  // altitude_km (circular orbits) or semi_major_axis_km
  if (orbit.Has("semi_major_axis_km") && orbit.Has("altitude_km")) {
    orbit.Fail("altitude_km", "and semi_major_axis_km both given: give one");
  }
  el.semi_major_axis = orbit.Has("semi_major_axis_km")
                           ? orbit.Number("semi_major_axis_km", 6478.0, 500000.0) * 1e3
                           : constants::kWgs84_Re + orbit.Number("altitude_km", 100.0, 400000.0) * 1e3;
  el.eccentricity = orbit.Number("eccentricity", 0.0, 0.99, 0.0);
  el.inclination = orbit.Number("inclination_deg", 0.0, 180.0) * constants::kDegToRad;
  el.raan = orbit.Number("raan_deg", -360.0, 360.0, 0.0) * constants::kDegToRad;
  el.arg_perigee = orbit.Number("arg_perigee_deg", -360.0, 360.0, 0.0) * constants::kDegToRad;
  el.true_anomaly = orbit.Number("true_anomaly_deg", -360.0, 360.0, 0.0) * constants::kDegToRad;
  return el;
}

namespace {

class PlantNode final : public Node {
 public:
  PlantNode(const NodeSpec& spec, const Scenario& sc) : Node(spec.name, spec.spacecraft_id), epoch_(astro::Epoch::FromIsoUtc(sc.epoch_utc)) {
    ConfigReader r = NodeConfig(spec, sc);
    max_step_ns_ = static_cast<int64_t>(std::llround(r.Number("max_step_s", 1e-3, 86400.0, 60.0) * 1e9));
    mass_ = r.Number("mass_kg", 1e-3, 1e7, 1000.0);

    ConfigReader orbit = r.Child("orbit");
    elements_ = ReadOrbitElements(orbit);
    orbit.Finish();

    ConfigReader att = r.Child("attitude");
    config_.J0_B = Vec3(att.Vector3("inertia_diag_kgm2", 1e-6, 1e9)).asDiagonal();
    // The initial attitude relative to N (q_NB), to the orbital frame O (q_OB) or to paper 000's Sun
    // target frame S at the epoch (q_SB): exactly one of them.
    int given = 0;
    std::string key = "q_NB";
    for (const char* k : {"q_NB", "q_OB", "q_LB", "q_SB"}) {
      if (att.Has(k)) {
        ++given;
        key = k;
      }
    }
    if (given > 1) att.Fail(key, "give one initial attitude: q_NB, q_OB, q_LB or q_SB");
    const auto q = given ? att.Numbers(key, 4, -1.0, 1.0) : std::vector<double>{1, 0, 0, 0};
    q_NB0_ = astro::Quat(q[0], q[1], q[2], q[3]);
    if (std::abs(q_NB0_.norm() - 1.0) > 1e-6) att.Fail(key, "must be a unit quaternion (scalar first)");
    attitude_reference_ = key == "q_OB" ? "orbital" : key == "q_LB" ? "lvlh" : key == "q_SB" ? "sun_target" : "inertial";
    w_NB_B0_ = att.Vector3("w_NB_B_degps", -360.0, 360.0, Vec3::Zero()) * constants::kDegToRad;
    att.Finish();

    if (r.Has("panels")) {
      ConfigReader panels = r.Child("panels");
      config_.panels = {true, panels.Number("Jx_kgm2", 0, 1e6), panels.Number("Jy_kgm2", 0, 1e6),
                        panels.Number("Jz_kgm2", 0, 1e6)};
      panel_angle0_ = panels.Number("angle_deg", -360, 360, 0.0) * constants::kDegToRad;
      panels.Finish();
    }
    if (r.Has("cmgs")) {
      ConfigReader cmgs = r.Child("cmgs");
      config_.cmgs.h0 = cmgs.Number("h0_Nms", 0, 1e5);
      const std::string layout = cmgs.Choice("layout", {"two_pair_coplanar"}, "two_pair_coplanar");
      // Paper 001: units 1, 2 with gimbal axes along body x, units 3, 4 along body y.
      astro::Mat3 c12, c34;
      c12 << 1, 0, 0, 0, 0, -1, 0, 1, 0;
      c34 << 0, 0, -1, 1, 0, 0, 0, -1, 0;
      config_.cmgs.C_BG = {c12, c12, c34, c34};
      const auto g = cmgs.Has("gimbal_angles_deg") ? cmgs.Numbers("gimbal_angles_deg", 4, -360, 360)
                                                   : std::vector<double>(4, 0.0);
      for (double a : g) gimbal_angles0_.push_back(a * constants::kDegToRad);
      cmgs.Finish();
    }

    ConfigReader forces = r.OptionalChild("models");
    config_.orbit.zonal_degree = static_cast<int>(forces.Integer("zonal_degree", 0, 6, 2));
    if (config_.orbit.zonal_degree == 1) forces.Fail("zonal_degree", "= 1 is not a zonal harmonic (0: point mass, 2..6)");
    config_.orbit.sun = forces.Bool("sun", false);
    config_.orbit.moon = forces.Bool("moon", false);
    config_.orbit.drag = forces.Bool("drag", false);
    config_.orbit.drag_area = forces.Number("drag_area_m2", 1e-6, 1e4, 1.0);
    config_.orbit.drag_coefficient = forces.Number("drag_coefficient", 0.1, 10.0, 2.2);
    config_.orbit.srp = forces.Bool("srp", false);
    config_.orbit.srp_area = forces.Number("srp_area_m2", 1e-6, 1e4, 1.0);
    config_.orbit.reflectivity = forces.Number("reflectivity", 0.0, 2.0, 1.3);
    config_.orbit.shadow = forces.Choice("shadow", {"cylindrical", "conical"}, "conical") == "conical"
                               ? astro::ShadowModel::kConical
                               : astro::ShadowModel::kCylindrical;
    config_.field = forces.Choice("magnetic_field", {"dipole", "igrf13"}, "dipole") == "igrf13"
                        ? plant::MagneticFieldModel::kIgrf13
                        : plant::MagneticFieldModel::kTiltedDipole;
    config_.gravity_gradient = forces.Bool("gravity_gradient", false);
    config_.magnetic_torque = forces.Bool("magnetic_torque", true);
    config_.ideal_attitude = forces.Bool("ideal_attitude", false);
    forces.Finish();

    ConfigReader tol = r.OptionalChild("integrator");
    config_.rel_tol = tol.Number("rel_tol", 1e-14, 1e-3, 1e-11);
    config_.abs_tol_position = tol.Number("abs_tol_position_m", 1e-9, 1e3, 1e-4);
    tol.Finish();
    write_truth_ = r.Bool("write_truth_csv", true);
    r.Finish();
    if (spec.name != sc.ClockNode().name) RunEveryStep();   // (a fleet's other plants: registry.cc, DeclarePlant)

    const runtime::PortTable ports = PlantPorts(config_.ideal_attitude);
    mtb_ = &DeclareInput<msg::MagnetorquerActuation>(ports, "mtb");
    cmg_ = &DeclareInput<msg::CmgActuation>(ports, "cmg");
    sad_ = &DeclareInput<msg::SolarArrayActuation>(ports, "sad");
    thruster_ = &DeclareInput<msg::ThrusterActuation>(ports, "thruster");
    if (config_.ideal_attitude) attitude_ = &DeclareInput<msg::AttitudeCommand>(ports, "attitude");
    events_out_ = &DeclareOutput<msg::OrbitEvent>(ports, "events");
    truth_out_ = &DeclareOutput<msg::PlantTruth>(ports, "truth");
    env_out_ = &DeclareOutput<msg::Environment>(ports, "environment");
  }

  void Initialize(const InitContext& init) override {
    const astro::CartesianState s = astro::ElementsToCartesian(elements_, constants::kEgm96_Mu);
    plant::SpacecraftState s0;
    s0.p_NB_N = s.p_NB_N;
    s0.v_NB_N = s.v_NB_N;
    s0.mass = mass_;
    s0.q_NB = InitialAttitude(s.p_NB_N, s.v_NB_N);
    s0.w_NB_B = w_NB_B0_;
    s0.panel_angle = panel_angle0_;
    s0.gimbal_angle = gimbal_angles0_;
    plant_ = std::make_unique<plant::SpacecraftPlant>(config_, epoch_, s0);
    inputs_.q_NB_cmd = s0.q_NB;   // ideal attitude: held until the first attitude command
    inputs_.w_NB_B_cmd = s0.w_NB_B;
    h0_ = plant_->AngularMomentumN();
    e0_ = plant_->RotationalEnergy();
    if (write_truth_ && !init.out_dir.empty()) {
      const std::string path = init.out_dir + "/truth.csv";
      truth_csv_ = runtime::OutputFile(path);
      truth_csv_.Write("step,t_ns,p_x,p_y,p_z,v_x,v_y,v_z,q_w,q_x,q_y,q_z,w_x,w_y,w_z\n");
    }
  }

  int64_t Step(const StepContext& ctx) override {
    // Actuation written at earlier steps: the latest sample holds until the next one. A malformed
    // sample fails the step (and the run) with its source named: never silently read as zero.
    for (const auto& a : mtb_->samples()) inputs_.m_B = Finite(Vec3(a.m_B()[0], a.m_B()[1], a.m_B()[2]), "dipole", a);
    for (const auto& a : sad_->samples()) inputs_.panel_rate = Finite(Vec3(a.panel_rate(), 0, 0), "panel rate", a).x();
    for (const auto& a : cmg_->samples()) {
      if (a.gimbal_rate().size() != gimbal_angles0_.size()) {
        throw std::invalid_argument("CMG actuation from '" + a.header().source_node().to_string() + "' has " +
                                    std::to_string(a.gimbal_rate().size()) + " gimbal rates; the plant has " +
                                    std::to_string(gimbal_angles0_.size()) + " CMGs");
      }
      inputs_.gimbal_rate.assign(a.gimbal_rate().begin(), a.gimbal_rate().end());
      for (double u : inputs_.gimbal_rate) Finite(Vec3(u, 0, 0), "gimbal rate", a);
    }
    for (const auto& a : thruster_->samples()) {
      const Vec3 u(a.u_thrust_B()[0], a.u_thrust_B()[1], a.u_thrust_B()[2]);
      inputs_.thrust_B = Finite(a.thrust() * u, "thrust", a);
      inputs_.p_thrust_B = Finite(Vec3(a.p_BT_B()[0], a.p_BT_B()[1], a.p_BT_B()[2]), "thrust point", a);
      inputs_.mass_flow = Finite(Vec3(a.mass_flow(), 0, 0), "mass flow", a).x();
      if (inputs_.mass_flow < 0) throw std::invalid_argument("negative propellant mass flow");
    }
    if (attitude_) {
      // Ideal attitude (docs/plant.md): the body takes the commanded attitude and rate from the step the
      // command was written at; without a command it keeps the initial attitude.
      for (const auto& a : attitude_->samples()) {
        const astro::Quat q(a.q_NB()[0], a.q_NB()[1], a.q_NB()[2], a.q_NB()[3]);
        if (!std::isfinite(q.norm()) || std::abs(q.norm() - 1.0) > 1e-6) {
          throw std::invalid_argument("attitude command from '" + a.header().source_node().to_string() +
                                      "': q_NB is not a unit quaternion (|q| = " + std::to_string(q.norm()) + ")");
        }
        inputs_.q_NB_cmd = q;
        inputs_.w_NB_B_cmd = Finite(Vec3(a.w_NB_B()[0], a.w_NB_B()[1], a.w_NB_B()[2]), "commanded rate", a);
      }
    }
    plant_->AdvanceTo(ctx.t_ns, inputs_);
    const plant::SpacecraftState& s = plant_->state();
    for (const auto& ev : plant_->TakeEvents()) {
      msg::OrbitEvent oe;
      oe.kind(ev.kind == astro::OrbitEventKind::kAscendingNode ? msg::EVENT_ASCENDING_NODE
              : ev.kind == astro::OrbitEventKind::kEclipseEntry ? msg::EVENT_ECLIPSE_ENTRY
                                                                 : msg::EVENT_ECLIPSE_EXIT);
      oe.event_time_ns(static_cast<int64_t>(std::llround(ev.t * 1e9)));
      for (int i = 0; i < 3; ++i) {
        oe.p_NB_N()[i] = ev.state.p_NB_N[i];
        oe.v_NB_N()[i] = ev.state.v_NB_N[i];
      }
      oe.mass(ev.state.mass);
      events_out_->Write(oe);
      ++events_published_;
    }

    msg::PlantTruth t;
    for (int i = 0; i < 3; ++i) {
      t.p_NB_N()[i] = s.p_NB_N[i];
      t.v_NB_N()[i] = s.v_NB_N[i];
      t.w_NB_B()[i] = s.w_NB_B[i];
    }
    astro::QuatToArray(s.q_NB, t.q_NB().data());
    t.mass(s.mass);
    t.panel_angle(s.panel_angle);
    t.panel_rate(inputs_.panel_rate);
    for (double a : s.gimbal_angle) t.gimbal_angle().push_back(a);
    for (double u : inputs_.gimbal_rate) t.gimbal_rate().push_back(u);
    const Vec3 h = plant_->AngularMomentumN();
    for (int i = 0; i < 3; ++i) t.h_total_N()[i] = h[i];
    t.kinetic_energy_rot(plant_->RotationalEnergy());
    truth_out_->Write(t);

    msg::Environment e;
    const Vec3 b_N = plant_->FieldN();
    const Vec3 b_B = s.q_NB.conjugate() * b_N;
    const Vec3 gg_B = plant_->GravityGradientTorqueB();
    const Vec3 sun_N = plant_->SunN();
    const Vec3 u_sun_N = sun_N.normalized();
    for (int i = 0; i < 3; ++i) {
      e.b_N()[i] = b_N[i];
      e.b_B()[i] = b_B[i];
      e.torque_gg_B()[i] = gg_B[i];
      e.u_sun_N()[i] = u_sun_N[i];
    }
    e.sun_distance(sun_N.norm());
    e.gmst(epoch_.Gmst(ctx.t_ns));
    e.sunlit_fraction(plant_->SunlitFraction());
    env_out_->Write(e);

    if (truth_csv_.is_open()) {
      // One row per step (a failed write fails the step, naming the file).
      // (%.17g: an exact round trip; runtime::CsvLine writes what printf would, faster.)
      line_.Uint(ctx.step).Int(ctx.t_ns);
      for (const double v : {s.p_NB_N[0], s.p_NB_N[1], s.p_NB_N[2], s.v_NB_N[0], s.v_NB_N[1], s.v_NB_N[2], s.q_NB.w(),
                             s.q_NB.x(), s.q_NB.y(), s.q_NB.z(), s.w_NB_B[0], s.w_NB_B[1], s.w_NB_B[2]}) {
        line_.General(v, 17);
      }
      truth_csv_.Write(line_.End());
    }
    return ctx.t_ns + max_step_ns_;
  }

  void Finalize(nlohmann::json& m) override {
    truth_csv_.Close();   // throws (the node fails, naming the file) if the disk took less than all
    if (!plant_) return;
    m["angular_momentum_rel_drift"] = (plant_->AngularMomentumN() - h0_).norm() / std::max(h0_.norm(), 1e-300);
    if (e0_ > 0) {
      m["rotational_energy_rel_drift"] = std::abs(plant_->RotationalEnergy() - e0_) / e0_;
    } else {
      m["rotational_energy_change_J"] = plant_->RotationalEnergy() - e0_;
    }
    m["plant_final_altitude_km"] = (plant_->state().p_NB_N.norm() - constants::kWgs84_Re) * 1e-3;
    m["plant_final_inertial_rate_degps"] = plant_->state().w_NB_B.norm() / constants::kDegToRad;
    m["plant_rhs_evaluations"] = plant_->rhs_evaluations();
    m["plant_events_published"] = events_published_;
  }

 private:
  // q_NB from the configured q and its reference: inertial N; orbital O (paper 000: o2 radial, o3 = -n);
  // sun_target S (paper 000, eq. 3: s2 to the Sun, s3 = s x n / |s x n|) at the epoch.
  astro::Quat InitialAttitude(const Vec3& p_N, const Vec3& v_N) const {
    if (attitude_reference_ == "inertial") return q_NB0_;
    const Vec3 n = p_N.cross(v_N).normalized();
    astro::Mat3 R;
    if (attitude_reference_ == "lvlh") {   // paper 001's L: z radial, y orbit normal, x = y x z
      const Vec3 z = p_N.normalized();
      R.col(0) = n.cross(z);
      R.col(1) = n;
      R.col(2) = z;
    } else if (attitude_reference_ == "orbital") {
      const Vec3 o2 = p_N.normalized(), o3 = -n;
      R.col(0) = o3.cross(o2);
      R.col(1) = o2;
      R.col(2) = o3;
    } else {
      const Vec3 s2 = astro::SunPositionN(epoch_, 0).normalized();
      const Vec3 s3 = s2.cross(n).normalized();
      R.col(0) = s2.cross(s3);
      R.col(1) = s2;
      R.col(2) = s3;
    }
    return (astro::Quat(R) * q_NB0_).normalized();
  }

  astro::Epoch epoch_;
  std::string attitude_reference_ = "inertial";
  plant::SpacecraftPlantConfig config_;
  plant::SpacecraftInputs inputs_;
  double mass_ = 1000;
  astro::OrbitalElements elements_{};
  astro::Quat q_NB0_;
  Vec3 w_NB_B0_;
  int64_t max_step_ns_;
  bool write_truth_ = true;
  std::unique_ptr<plant::SpacecraftPlant> plant_;
  Vec3 h0_;
  double e0_ = 0;
  runtime::OutputFile truth_csv_;
  runtime::CsvLine line_;   // (its buffer, kept from row to row)
  template <class M>
  static Vec3 Finite(const Vec3& v, const char* what, const M& sample) {
    if (!v.allFinite()) {
      throw std::invalid_argument(std::string(what) + " from '" + sample.header().source_node().to_string() +
                                  "' is not finite: rejected");
    }
    return v;
  }
  double panel_angle0_ = 0;
  std::vector<double> gimbal_angles0_;
  uint64_t events_published_ = 0;
  Input<msg::MagnetorquerActuation>* mtb_;
  Input<msg::CmgActuation>* cmg_;
  Input<msg::SolarArrayActuation>* sad_;
  Input<msg::ThrusterActuation>* thruster_;
  Input<msg::AttitudeCommand>* attitude_ = nullptr;
  Output<msg::OrbitEvent>* events_out_;
  Output<msg::PlantTruth>* truth_out_;
  Output<msg::Environment>* env_out_;
};

}  // namespace

runtime::PortTable PlantPorts(bool ideal_attitude) {
  runtime::PortTable table = {
      runtime::InPort<msg::MagnetorquerActuation>("mtb", topics::kMtbActuation),
      runtime::InPort<msg::CmgActuation>("cmg", topics::kCmgActuation),
      runtime::InPort<msg::SolarArrayActuation>("sad", topics::kSadActuation),
      runtime::InPort<msg::ThrusterActuation>("thruster", topics::kThrusterActuation),
      runtime::OutPort<msg::OrbitEvent>("events", topics::kOrbitEvent),
      runtime::OutPort<msg::PlantTruth>("truth", topics::kPlantTruth, QosKind::kData, OutputRate::kEveryStep),
      runtime::OutPort<msg::Environment>("environment", topics::kEnvironment, QosKind::kData, OutputRate::kEveryStep),
  };
  if (ideal_attitude) table.push_back(runtime::InPort<msg::AttitudeCommand>("attitude", topics::kAttitudeCommand));
  return table;
}

std::unique_ptr<Node> MakePlantNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<PlantNode>(spec, scenario);
}

}  // namespace satsim::nodes
