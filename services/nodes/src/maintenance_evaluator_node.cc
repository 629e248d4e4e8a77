// Truth-side evaluation of paper 002's orbit maintenance (the metrics of issue 7, docs/ground.md), from
// the plant's truth and ascending-node events, never from what the FSW or the ground believe:
//   per revolution (at its ascending node): h_pi, RAAN-drift deviation (from the reference the ground
//   uses: ground::ReferenceOf), whether a correction attitude is allowed over the apogee and the perigee
//   windows (allowed_orbit_fraction);
//   during every interval with a thruster open: the Sun limits from the true attitude and the Sun
//   (sun_constraint_violations), the velocity increment (thrust x dt / mass) and the burns (valve openings);
//   at the end: the same year without corrections (uncontrolled_hp_drift_km) and, unless switched off, the
//   library's closed loop without DDS (ground::SimulateMaintenance) with the same configuration, side by side.
// Writes DIR/maintenance_orbits.csv, maintenance_uncontrolled.csv, maintenance_library.csv and
// maintenance_burns.csv for the figures (scenarios/plots/molniya_maintenance.gp).
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>

#include "maintenance_nodes.h"
#include "satsim/ground/planner.h"
#include "satsim/ground/sun_arcs.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/files.h"
#include "satsim/astro/constants.h"
#include "satsim/astro/ephemeris.h"
#include "satsim/astro/kepler.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using Eigen::Vector3d;

namespace {

using constants::kDeg;

struct Revolution {
  ground::OrbitSample sample;
  std::string apogee_attitudes, perigee_attitudes;
};

struct ExecutedBurn {
  double t_start = 0, duration = 0, dv = 0;
  int sun_violations = 0;
};

class MaintenanceEvaluatorNode final : public Node {
 public:
  MaintenanceEvaluatorNode(const NodeSpec& spec, const Scenario& sc)
      : Node(spec.name, spec.spacecraft_id), epoch_(astro::Epoch::FromIsoUtc(sc.epoch_utc)), duration_ns_(sc.duration_ns) {
    setup_ = ReadMaintenanceSetup(sc, spec.spacecraft);
    ConfigReader r = NodeConfig(spec, sc);
    compare_ = r.Bool("compare_with_library", true);
    r.Finish();
    RunEveryStep();
    truth_ = &DeclareInput<msg::PlantTruth>(MaintenanceEvaluatorPorts(), "truth");
    env_ = &DeclareInput<msg::Environment>(MaintenanceEvaluatorPorts(), "environment");
    events_ = &DeclareInput<msg::OrbitEvent>(MaintenanceEvaluatorPorts(), "events");
    thruster_ = &DeclareInput<msg::ThrusterStatus>(MaintenanceEvaluatorPorts(), "thruster");
  }

  void Initialize(const InitContext& init) override {
    out_dir_ = init.out_dir;
    const astro::CartesianState c = astro::ElementsToCartesian(setup_.initial, constants::kEgm96_Mu);
    start_ = {c.p_NB_N, c.v_NB_N, setup_.mass};
    ref_ = ground::ReferenceOf(epoch_, start_, setup_.config);
    if (out_dir_.empty()) return;
    const std::string path = out_dir_ + "/maintenance_orbits.csv";
    csv_ = runtime::OutputFile(path);
    csv_.Printf("t_days,perigee_height_km,raan_drift_deviation_deg,apogee_attitudes,perigee_attitudes,"
                       "hp_min_km,hp_max_km,raan_dev_max_deg\n");
  }

  int64_t Step(const StepContext& ctx) override {
    const msg::PlantTruth* t = truth_->latest();
    const msg::Environment* env = env_->latest();
    if (!t || !env || t->header().sim_time_ns() != ctx.t_ns) throw std::runtime_error("no plant truth for this step");
    // The interval that just ended, with the thrusters as the device left them at its start.
    if (thrusting_ && last_t_ns_ >= 0 && ctx.t_ns > last_t_ns_) {
      const double dt = (ctx.t_ns - last_t_ns_) * 1e-9;
      const double dv = thrust_ * dt / (0.5 * (last_mass_ + t->mass()));
      burns_.back().dv += dv;
      burns_.back().duration += dt;
      total_dv_ += dv;
      // The attitude of the interval (the ideal plant held it) against the Sun.
      const Eigen::Quaterniond q_NB(t->q_NB()[0], t->q_NB()[1], t->q_NB()[2], t->q_NB()[3]);
      const Vector3d u_sun_B = q_NB.conjugate() * Vector3d(env->u_sun_N().data());
      ++sun_checks_;
      if (!ground::LimitsHoldInBody(u_sun_B, setup_.config.limits)) {
        ++sun_violations_;
        ++burns_.back().sun_violations;
        spdlog::warn("evaluator: Sun limit broken during a burn at t = {:.0f} s: Sun-Y {:.2f} deg (<= {:.2f}), "
                     "Sun to X-Y plane {:.2f} deg (<= {:.2f})",
                     ctx.t(), std::acos(std::clamp(u_sun_B.y(), -1.0, 1.0)) / kDeg,
                     90 - setup_.config.limits.delta / kDeg, std::asin(std::min(1.0, std::abs(u_sun_B.z()))) / kDeg,
                     setup_.config.limits.psi / kDeg);
      }
    }
    for (const auto& e : events_->samples()) {
      if (e.kind() != msg::EVENT_ASCENDING_NODE) continue;
      astro::OrbitEventRecord rec{astro::OrbitEventKind::kAscendingNode, e.event_time_ns() * 1e-9,
                                  {Vector3d(e.p_NB_N().data()), Vector3d(e.v_NB_N().data()), e.mass()}};
      AddRevolution(rec, e.event_time_ns());
    }
    for (const auto& s : thruster_->samples()) {
      const bool open = s.valves_open_mask() != 0;
      if (open && !thrusting_) burns_.push_back({ctx.t(), 0, 0, 0});
      thrusting_ = open;
      thrust_ = s.thrust();
    }
    last_t_ns_ = ctx.t_ns;
    last_mass_ = t->mass();
    end_mass_ = t->mass();
    return kNever;   // runs at every step (RunEveryStep)
  }

  void Finalize(nlohmann::json& m) override {
    const ground::MaintenanceConfig& cfg = setup_.config;
    std::vector<ground::OrbitSample> samples;
    int allowed = 0;
    for (const auto& r : revolutions_) {
      samples.push_back(r.sample);
      allowed += !r.apogee_attitudes.empty() && !r.perigee_attitudes.empty();
    }
    const ground::BoundsSummary b = ground::SummarizeBounds(samples, cfg);
    m["revolutions"] = revolutions_.size();
    m["allowed_orbit_fraction"] = revolutions_.empty() ? 0.0 : static_cast<double>(allowed) / revolutions_.size();
    m["hp_min_km"] = b.hp_min_km;
    m["hp_max_km"] = b.hp_max_km;
    m["hp_bounds_km"] = {cfg.hp_min_km, cfg.hp_max_km};
    m["raan_dev_max_deg"] = b.raan_dev_max_deg;
    m["raan_bounds_deg"] = {-cfg.raan_dev_max_deg, cfg.raan_dev_max_deg};
    m["bound_violations"] = b.bound_violations;
    m["burns"] = burns_.size();
    m["total_dv_mps"] = total_dv_;
    m["propellant_kg"] = setup_.mass - end_mass_;
    m["sun_constraint_violations"] = sun_violations_;
    m["sun_constraint_checks"] = sun_checks_;
    m["nominal_raan_rate_degpd"] = ref_.rate / kDeg * 86400;

    // The same time span without corrections, from the same start.
    const double t_end = duration_ns_ * 1e-9;
    const auto none = ground::PredictOrbits(epoch_, start_, 0, t_end, cfg, ref_.rate, ref_.raan_ref, ref_.t_ref);
    if (!none.empty()) {
      const ground::BoundsSummary u = ground::SummarizeBounds(none, cfg);
      m["uncontrolled_hp_drift_km"] = none.back().hp_km - none.front().hp_km;
      m["uncontrolled_hp_min_km"] = u.hp_min_km;
      m["uncontrolled_hp_max_km"] = u.hp_max_km;
      m["uncontrolled_raan_dev_max_deg"] = u.raan_dev_max_deg;
      m["uncontrolled_bound_violations"] = u.bound_violations;
    }
    if (compare_ && setup_.planner != "none") {
      spdlog::info("evaluator: the library's closed loop (SimulateMaintenance, no DDS) over the same {:.1f} days",
                   t_end / 86400);
      const auto lib = ground::SimulateMaintenance(epoch_, setup_.initial, setup_.mass, cfg, t_end / (365.25 * 86400),
                                                   setup_.cycle, true, setup_.planner == "naive");
      m["library_burns"] = lib.burns.size();
      m["library_total_dv_mps"] = lib.total_dv;
      m["library_propellant_kg"] = lib.propellant;
      m["library_hp_min_km"] = lib.hp_min_km;
      m["library_hp_max_km"] = lib.hp_max_km;
      m["library_raan_dev_max_deg"] = lib.raan_dev_max_deg;
      m["library_bound_violations"] = lib.bound_violations;
      m["library_sun_constraint_violations"] = lib.sun_constraint_violations;
      if (!out_dir_.empty()) WriteSeries(out_dir_ + "/maintenance_library.csv", lib.orbits);
    }
    if (out_dir_.empty()) return;
    csv_.Close();
    WriteSeries(out_dir_ + "/maintenance_uncontrolled.csv", none);
    runtime::OutputFile f(out_dir_ + "/maintenance_burns.csv");
    f.Write("t_start_days,duration_s,dv_mps,sun_violations\n");
    for (const auto& x : burns_) f.Printf("%.6f,%.1f,%.5f,%d\n", x.t_start / 86400, x.duration, x.dv, x.sun_violations);
    f.Close();
  }

 private:
  void AddRevolution(const astro::OrbitEventRecord& rec, int64_t t_ns) {
    Revolution r;
    r.sample = ground::NodeSample(rec, ref_);
    const Vector3d u_sun_N = astro::SunPositionN(epoch_, t_ns).normalized();
    const astro::OrbitalElements& el = r.sample.el;
    const ground::SunAngles sun = ground::SunAnglesOf(
        ground::SunInOrbitPlaneFrame(u_sun_N, el.raan, el.inclination, el.arg_perigee));
    const auto& w = setup_.config.windows;
    r.apogee_attitudes = ground::AttitudesCovering(sun, setup_.config.limits, M_PI, w.apogee_half_width);
    r.perigee_attitudes = ground::AttitudesCovering(sun, setup_.config.limits, 0.0, w.perigee_half_width);
    if (csv_.is_open()) {
      csv_.Printf("%.5f,%.3f,%.5f,%s,%s,%.1f,%.1f,%.3f\n", r.sample.t / 86400, r.sample.hp_km,
                   r.sample.raan_dev_deg, r.apogee_attitudes.c_str(), r.perigee_attitudes.c_str(),
                   setup_.config.hp_min_km, setup_.config.hp_max_km, setup_.config.raan_dev_max_deg);
    }
    revolutions_.push_back(std::move(r));
  }

  void WriteSeries(const std::string& path, const std::vector<ground::OrbitSample>& s) const {
    runtime::OutputFile f(path);
    f.Write("t_days,perigee_height_km,raan_drift_deviation_deg\n");
    for (const auto& o : s) f.Printf("%.5f,%.3f,%.5f\n", o.t / 86400, o.hp_km, o.raan_dev_deg);
    f.Close();
  }

  astro::Epoch epoch_;
  int64_t duration_ns_;
  MaintenanceSetup setup_;
  bool compare_ = true;
  std::string out_dir_;
  astro::OrbitState start_;
  ground::MaintenanceReference ref_;
  runtime::OutputFile csv_;
  std::vector<Revolution> revolutions_;
  std::vector<ExecutedBurn> burns_;
  bool thrusting_ = false;
  double thrust_ = 0, total_dv_ = 0, last_mass_ = 0, end_mass_ = 0;
  int64_t last_t_ns_ = -1;
  int sun_violations_ = 0;
  uint64_t sun_checks_ = 0;
  Input<msg::PlantTruth>* truth_;
  Input<msg::Environment>* env_;
  Input<msg::OrbitEvent>* events_;
  Input<msg::ThrusterStatus>* thruster_;
};

}  // namespace

const runtime::PortTable& MaintenanceEvaluatorPorts() {
  static const runtime::PortTable table = {
      runtime::InPort<msg::PlantTruth>("truth", topics::kPlantTruth),
      runtime::InPort<msg::Environment>("environment", topics::kEnvironment),
      runtime::InPort<msg::OrbitEvent>("events", topics::kOrbitEvent),
      runtime::InPort<msg::ThrusterStatus>("thruster", topics::kThrusterStatus),
  };
  return table;
}

std::unique_ptr<Node> MakeMaintenanceEvaluatorNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<MaintenanceEvaluatorNode>(spec, scenario);
}

}  // namespace satsim::nodes
