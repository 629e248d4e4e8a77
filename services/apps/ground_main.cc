// satsim-ground: the ground station.
//   satsim-ground allowed SCENARIO [--years 7] [--out DIR] [--apogee-window-deg 20] [--perigee-window-deg 10]
//                 [--psi-deg 30] [--delta-deg 0]
//       paper 002's allowed-orbit series (figure 6) for the scenario's plant orbit and epoch:
//       DIR/allowed_orbits.csv, DIR/plots/fig6_allowed_orbits.png, and the allowed fraction.
//   satsim-ground maintain SCENARIO [--years 1] [--planner all|paper|naive|none] [--out DIR]
//       the planner closed on a propagated orbit, without DDS (the library reference of the closed loop).
//   satsim-ground plan SCENARIO --from T0 --to T1 --out PLAN.json [--first-sequence N]
//       the burns of [T0, T1] as time-tagged telecommands, printed and written.
//   satsim-ground uplink PLAN.json [--scenario FILE] [--wait-executed] [--timeout-s 60]
//       sends a plan's telecommands to a running simulation (through its ground station) and reports
//       each ACK or NACK (exit 0: all accepted, 1: some refused, 2: no simulation or no answer).
//   satsim-ground uplink PLAN.json --ccsds [127.0.0.1:PORT] [--tm-port P] [--wait-executed] [--timeout-s 60]
//       the same plan as PUS-C TC(11,4) time-tagged activities through the scenario's CCSDS ground link
//       (docs/ground-link.md), as a ground system would; prints every TM(1,x) and TM(5,x) answer.
//   satsim-ground tm [--scenario FILE | --port 10015] [--count N] [--timeout-s S]
//       listens on the ground link's TM port and prints each TM packet decoded, one line each.
//   satsim-ground mdb [--out FILE] [--cosmos DIR]
//       the ground link's XTCE mission database (groundstation/mdb/satsim.xml is its output), and its
//       OpenC3 COSMOS plugin (groundstation/cosmos is its output).
//   The maintenance values (bounds, thrust, Isp, mass, cycle) come from the scenario's ground_station and
//   thruster nodes (nodes::ReadMaintenanceSetup); the command-line options override them.
//   satsim-ground --scenario FILE --process NAME [--out DIR]
//       hosts the scenario's ground-station nodes over DDS (as every satsim-<kind> executable).
#include <CLI/CLI.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>

#include "satsim/ground/allowed_orbits.h"
#include "satsim/ground/planner.h"
#include "satsim/ground/plan_file.h"
#include "satsim/ground/telecommand_plan.h"
#include <nlohmann/json.hpp>
#include <fstream>
#include "satsim/nodes/registry.h"
#include "satsim/ground/burn_effects.h"
#include "satsim/astro/constants.h"
#include "satsim/astro/epoch.h"
#include "satsim/link/loopback_udp.h"
#include "satsim/link/pus.h"
#include "satsim/link/cosmos.h"
#include "satsim/link/xtce.h"
#include "satsim/runtime/dds_bus.h"
#include "satsim/runtime/files.h"
#include "satsim/runtime/message_traits.h"
#include "satsim/runtime/scenario.h"
#include "satsim/runtime/topics.h"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <thread>

int NodeProcessMain(int argc, char** argv);

using namespace satsim;
namespace fs = std::filesystem;

namespace {

// A fleet (docs/scenario.md, "Several spacecraft"): the ground commands plan and command one spacecraft,
// named by --spacecraft (never the first by default). The view keeps that spacecraft's nodes and the shared
// ones, and its id; its DDS stays the fleet's.
std::string g_spacecraft;   // --spacecraft
runtime::Scenario LoadSingleSpacecraft(const std::string& path) {
  runtime::Scenario sc = runtime::LoadScenario(path);
  if (!sc.fleet()) {
    if (!g_spacecraft.empty()) {
      throw runtime::ScenarioError(path + ": --spacecraft " + g_spacecraft + " is for a fleet's scenario; this one has one spacecraft");
    }
    return sc;
  }
  std::string names;
  for (const auto& c : sc.spacecraft) names += (names.empty() ? "" : ", ") + c.name;
  if (g_spacecraft.empty()) {
    throw runtime::ScenarioError(path + ": a fleet of " + std::to_string(sc.spacecraft.size()) + " spacecraft (" + names +
                                 "): give --spacecraft NAME");
  }
  const runtime::SpacecraftSpec* c = sc.FindSpacecraft(g_spacecraft);
  if (!c) throw runtime::ScenarioError(path + ": --spacecraft " + g_spacecraft + " is not one of the fleet's (" + names + ")");
  std::vector<runtime::NodeSpec> kept;
  for (const auto& n : sc.nodes) {
    if (n.spacecraft == g_spacecraft || n.spacecraft.empty()) kept.push_back(n);
  }
  sc.nodes = kept;
  sc.spacecraft_id = c->id;
  return sc;
}

// A folder for outputs, or an error naming it (a failed create is not a crash later).
void CreateFolder(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the folder " + dir + ": " + ec.message());
}


using constants::kDeg;

int Allowed(const std::string& scenario_path, const std::string& out, const ground::AllowedSeriesOptions& opt) {
  const runtime::Scenario sc = LoadSingleSpacecraft(scenario_path);
  const runtime::NodeSpec& plant_spec = sc.ClockNode();
  if (plant_spec.kind != "plant") throw std::runtime_error(sc.file + ": the scenario has no plant (its orbit is needed)");
  const runtime::ConfigReader plant = nodes::NodeConfig(plant_spec, sc);
  const astro::OrbitalElements el = nodes::ReadOrbitElements(plant.Child("orbit"));
  std::printf("%s: allowed-orbit series over %.1f years from %s (a %.0f km, e %.4f, i %.2f deg)\n", sc.name.c_str(),
              opt.years, sc.epoch_utc.c_str(), el.semi_major_axis * 1e-3, el.eccentricity, el.inclination / kDeg);
  const auto series = ground::AllowedOrbitSeries(astro::Epoch::FromIsoUtc(sc.epoch_utc), el, opt, [](double f) {
    std::printf("  %3.0f %%\r", f * 100);
    std::fflush(stdout);
  });
  CreateFolder(out + "/plots");
  const std::string csv = out + "/allowed_orbits.csv";
  ground::WriteAllowedSeriesCsv(series, csv);
  std::printf("  %zu orbits: allowed at the apogee %.1f %%, at the perigee %.1f %%, both %.1f %% -> %s\n",
              series.orbits.size(), series.apogee_fraction * 100, series.perigee_fraction * 100,
              series.allowed_fraction * 100, csv.c_str());
  double hp_min = 1e30, hp_max = -1e30, dev_max = 0;
  for (const auto& o : series.orbits) {
    hp_min = std::min(hp_min, o.perigee_height_km);
    hp_max = std::max(hp_max, o.perigee_height_km);
    dev_max = std::max(dev_max, std::abs(o.raan_drift_deviation_deg));
  }
  std::printf("  without corrections: perigee height %.1f .. %.1f km (from %.1f), RAAN-drift deviation up to %.3f deg "
              "(nominal drift %.5f deg/day)\n",
              hp_min, hp_max, series.orbits.front().perigee_height_km, dev_max, series.nominal_raan_rate_degpd);
  const std::string gp = std::string(SATSIM_GROUND_PLOTS) + "/allowed_orbits.gp";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string dir = "dir='" + fs::absolute(out).string() + "'";
    execl("/usr/bin/gnuplot", "gnuplot", "-e", dir.c_str(), gp.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    std::printf("  figures: %s/plots/fig6_allowed_orbits.png, fig7_uncontrolled_hp_raan.png\n", out.c_str());
  } else {
    std::printf("  figure: gnuplot failed (%s)\n", gp.c_str());
  }
  return 0;
}

struct OrbitOfScenario {
  runtime::Scenario sc;
  astro::OrbitalElements el;
  double mass = 1000;
};
OrbitOfScenario LoadOrbit(const std::string& scenario_path) {
  OrbitOfScenario o;
  o.sc = LoadSingleSpacecraft(scenario_path);
  const runtime::NodeSpec& plant_spec = o.sc.ClockNode();
  if (plant_spec.kind != "plant") throw std::runtime_error(o.sc.file + ": the scenario has no plant (its orbit is needed)");
  const runtime::ConfigReader plant = nodes::NodeConfig(plant_spec, o.sc);
  o.el = nodes::ReadOrbitElements(plant.Child("orbit"));
  o.mass = plant.Number("mass_kg", 1e-3, 1e7, 1000.0);
  return o;
}

int Maintain(const std::string& scenario_path, const std::string& out, const ground::MaintenanceConfig& cfg,
             double years, double cycle_days, const std::string& mode) {
  const OrbitOfScenario o = LoadOrbit(scenario_path);
  std::printf("%s: maintenance over %.2f years, planner '%s', h_pi band [%.0f, %.0f] km, |RAAN-drift deviation| <= %.2f deg\n",
              o.sc.name.c_str(), years, mode.c_str(), cfg.hp_min_km, cfg.hp_max_km, cfg.raan_dev_max_deg);
  const auto r = ground::SimulateMaintenance(astro::Epoch::FromIsoUtc(o.sc.epoch_utc), o.el, o.mass, cfg, years,
                                             cycle_days * 86400, mode != "none", mode == "naive", [](double f) {
                                               std::printf("  %3.0f %%\r", f * 100);
                                               std::fflush(stdout);
                                             });
  CreateFolder(out);
  runtime::OutputFile f(out + "/maintenance_" + mode + ".csv");   // every write checked: IoError names the file
  f.Write("t_days,perigee_height_km,raan_drift_deviation_deg\n");
  for (const auto& s : r.orbits) f.Printf("%.5f,%.3f,%.5f\n", s.t / 86400, s.hp_km, s.raan_dev_deg);
  f.Close();
  runtime::OutputFile b_csv(out + "/burns_" + mode + ".csv");
  b_csv.Write("t_start_days,duration_s,dv_mps,at_apogee,attitude,rule,predicted_hp_km\n");
  for (const auto& b : r.burns) {
    b_csv.Printf("%.5f,%.1f,%.4f,%d,%s,%s,%.2f\n", b.t_start / 86400, b.duration, b.dv, b.at_apogee, b.attitude.c_str(),
                 b.rule.c_str(), b.predicted_hp_km);
  }
  b_csv.Close();
  std::printf("  hp_min_km %.1f  hp_max_km %.1f  raan_dev_max_deg %.3f  bound_violations %d  burns %zu  total_dv_mps %.2f"
              "  propellant_kg %.3f  sun_constraint_violations %d\n",
              r.hp_min_km, r.hp_max_km, r.raan_dev_max_deg, r.bound_violations, r.burns.size(), r.total_dv, r.propellant,
              r.sun_constraint_violations);
  return 0;
}

// satsim-ground plan: the burns of [t0, t1] for the scenario's orbit (propagated without corrections to t0;
// a live ground station plans from telemetry instead), as time-tagged telecommands in a JSON file.
int Plan(const std::string& scenario_path, double t0, double t1, const std::string& out, ground::MaintenanceConfig cfg,
         uint32_t first_sequence, double settle) {
  if (!(t1 > t0) || t0 < 0) throw std::invalid_argument("--to must be after --from, both >= 0 s");
  const OrbitOfScenario o = LoadOrbit(scenario_path);
  const astro::Epoch epoch = astro::Epoch::FromIsoUtc(o.sc.epoch_utc);
  const astro::CartesianState c = astro::ElementsToCartesian(o.el, constants::kEgm96_Mu);
  // The RAAN reference and nominal drift as SimulateMaintenance takes them.
  const ground::MaintenanceReference ref = ground::ReferenceOf(epoch, {c.p_NB_N, c.v_NB_N, o.mass}, cfg);
  astro::OrbitPropagator prop(cfg.forces, epoch, {c.p_NB_N, c.v_NB_N, o.mass}, {}, 0.0, false);
  prop.PropagateTo(t0);
  cfg.horizon = t1 - t0;
  cfg.lead_time = 0;
  const auto burns = ground::PlanCorrections(epoch, prop.state(), t0, cfg, ref.rate, ref.raan_ref, ref.t_ref);
  std::vector<ground::PlannedBurn> in_window;
  for (const auto& b : burns) {
    if (b.t_start >= t0 && b.t_start + b.duration <= t1) in_window.push_back(b);
  }
  const auto tcs = ground::BurnsToTelecommands(in_window, first_sequence, settle);
  nlohmann::json j;
  j["scenario"] = o.sc.name;
  j["scenario_file"] = fs::absolute(o.sc.file).string();
  if (!g_spacecraft.empty()) j["spacecraft"] = g_spacecraft;
  j["epoch_utc"] = o.sc.epoch_utc;
  j["from_s"] = t0;
  j["to_s"] = t1;
  const ground::BurnsCost cost = ground::CostOfBurns(in_window, cfg.thrust, cfg.isp, prop.state().mass);
  const double dv = cost.total_dv, propellant = cost.propellant;
  for (const auto& b : in_window) {
    j["burns"].push_back({{"t_start_s", b.t_start}, {"duration_s", b.duration}, {"dv_mps", b.dv},
                          {"at_apogee", b.at_apogee}, {"attitude", b.attitude}, {"rule", b.rule},
                          {"predicted_hp_km", b.predicted_hp_km}});
  }
  j["total_dv_mps"] = dv;
  j["propellant_kg"] = propellant;
  std::printf("%s: plan for [%.0f, %.0f] s: %zu burns, %.2f m/s, %.3f kg; %zu telecommands\n", o.sc.name.c_str(), t0,
              t1, in_window.size(), dv, propellant, tcs.size());
  for (const auto& f : tcs) {
    j["telecommands"].push_back({{"sequence_number", f.sequence_number}, {"command", link::TcName(f.command)},
                                 {"command_id", f.command}, {"exec_time_ns", f.exec_time_ns}, {"args", f.args},
                                 {"crc32", f.crc32}});
    std::string args;
    for (double a : f.args) args += (args.empty() ? "" : ", ") + std::to_string(a);
    std::printf("  #%-5u %12.1f s  %-14s [%s]\n", f.sequence_number, f.exec_time_ns * 1e-9, link::TcName(f.command),
                args.c_str());
  }
  if (j["telecommands"].is_null()) j["telecommands"] = nlohmann::json::array();
  runtime::WriteFileAtomically(out, j.dump(2) + "\n");   // whole or absent; IoError names the file
  std::printf("plan written: %s\n", out.c_str());
  return 0;
}

// Command-line values that override the scenario's (NaN: not given).
struct Overrides {
  double hp_min_km = NAN, hp_max_km = NAN, raan_dev_max_deg = NAN, thrust = NAN, isp = NAN, cycle_days = NAN;
  void Add(CLI::App* app) {
    app->add_option("--hp-min-km", hp_min_km, "perigee-height band, lower bound (default: the scenario's)");
    app->add_option("--hp-max-km", hp_max_km, "perigee-height band, upper bound");
    app->add_option("--raan-dev-max-deg", raan_dev_max_deg, "|RAAN-drift deviation| bound");
    app->add_option("--thrust-N", thrust, "thrust (default: the scenario's thruster)");
    app->add_option("--isp-s", isp, "specific impulse");
  }
  nodes::MaintenanceSetup Apply(const std::string& scenario_path) const {
    nodes::MaintenanceSetup m = nodes::ReadMaintenanceSetup(LoadSingleSpacecraft(scenario_path), g_spacecraft);
    auto set = [](double v, double& to) {
      if (!std::isnan(v)) to = v;
    };
    set(hp_min_km, m.config.hp_min_km);
    set(hp_max_km, m.config.hp_max_km);
    set(raan_dev_max_deg, m.config.raan_dev_max_deg);
    set(thrust, m.config.thrust);
    set(isp, m.config.isp);
    if (!std::isnan(cycle_days)) m.cycle = cycle_days * 86400;
    if (!(m.config.hp_max_km > m.config.hp_min_km)) throw std::invalid_argument("--hp-max-km must be above --hp-min-km");
    return m;
  }
};

// What answers an uplink, in arrival order: the FSW's ACKs (satsim/tc/ack) and the ground station's decisions
// (satsim/ground/uplink/status).
struct Answer {
  bool from_station = false;
  msg::TelecommandAck ack;
  msg::UplinkStatus status;
};
class Answers {
 public:
  template <class T>
  class Sink final : public runtime::SampleSink {
   public:
    explicit Sink(Answers& to) : to_(to) {}
    void OnSample(const void* sample) override {
      std::lock_guard<std::mutex> lock(to_.mutex);
      Answer a;
      if constexpr (std::is_same_v<T, msg::UplinkStatus>) {
        a.from_station = true;
        a.status = *static_cast<const T*>(sample);
      } else {
        a.ack = *static_cast<const T*>(sample);
      }
      to_.all.push_back(std::move(a));
      to_.cv.notify_all();
    }

   private:
    Answers& to_;
  };
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<Answer> all;
  Sink<msg::TelecommandAck> acks{*this};
  Sink<msg::UplinkStatus> statuses{*this};
};

// The run of scenario `name` on the domain, found from its participants' USER_DATA (docs/reliability.md):
// exactly one must be there, or the operator names it with --run-id.
std::string FindRun(const runtime::DdsOptions& base, const std::string& name, double wait_s) {
  runtime::DdsOptions o = base;
  o.run_id.clear();   // (the default partition: participant discovery sees every run)
  o.participant_name = "satsim-ground-uplink (looking for runs)";
  runtime::DdsBus probe(o);
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration<double>(wait_s);
  std::set<std::string> runs;
  // Participant discovery takes a few announcement periods; a run shows all its processes in that time.
  while (Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    runs.clear();
    for (const auto& c : probe.Discovered()) {
      // (Secured: only participants the handshake authenticated; participant announcements are plain.)
      if (!probe.identity().empty() && c.identity.empty()) continue;
      if (c.satsim && c.scenario == name && !c.run_id.empty()) runs.insert(c.run_id);
    }
    if (!runs.empty() && Clock::now() + std::chrono::duration<double>(wait_s / 2) > deadline) break;
  }
  if (runs.empty()) {
    throw std::runtime_error("no run of scenario '" + name + "' on domain " + std::to_string(base.domain_id) +
                             " within " + std::to_string(static_cast<int>(wait_s)) + " s: is it running?" +
                             (probe.identity().empty() ? " (a secured run, docs/security.md, is visible only to an "
                                                         "authenticated participant: --identity DIR/operator)"
                                                       : ""));
  }
  if (runs.size() > 1) {
    std::string list;
    for (const auto& r : runs) list += (list.empty() ? "" : ", ") + r;
    throw std::runtime_error(std::to_string(runs.size()) + " runs of scenario '" + name + "' on domain " +
                             std::to_string(base.domain_id) + " (" + list + "): say which with --run-id");
  }
  return *runs.begin();
}

// A plan file, every field checked before anything is sent (ground/plan_file.h); `scenario_path` becomes the
// plan's scenario when it was not given.
ground::PlanFile LoadPlan(const std::string& plan_path, std::string& scenario_path) {
  std::ifstream in(plan_path);
  if (!in) throw std::runtime_error("cannot read " + plan_path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error("cannot read " + plan_path);
  ground::PlanFile plan = ground::ReadPlan(text, plan_path);
  if (scenario_path.empty()) scenario_path = plan.scenario_file;
  if (scenario_path.empty()) throw std::runtime_error(plan_path + " names no scenario_file: give --scenario");
  return plan;
}

int Uplink(const std::string& plan_path, std::string scenario_path, bool wait_executed, bool immediate, double timeout_s,
           std::string run_id, const std::string& identity) {
  const ground::PlanFile plan = LoadPlan(plan_path, scenario_path);
  if (!g_spacecraft.empty() && !plan.spacecraft.empty() && g_spacecraft != plan.spacecraft) {
    throw std::runtime_error(plan_path + " is a plan for spacecraft '" + plan.spacecraft + "', not --spacecraft " + g_spacecraft);
  }
  if (g_spacecraft.empty()) g_spacecraft = plan.spacecraft;   // (a fleet's plan names its spacecraft)
  const runtime::Scenario sc = LoadSingleSpacecraft(scenario_path);
  std::vector<msg::Telecommand> tcs;
  for (const auto& f : plan.telecommands) {
    msg::Telecommand tc;
    tc.spacecraft_id(sc.spacecraft_id);
    tc.header().source_node("satsim-ground-uplink");
    tc.sequence_number(f.sequence_number);
    tc.command(static_cast<msg::TelecommandId>(f.command));
    tc.exec_time_ns(f.exec_time_ns);
    for (double a : f.args) tc.args().push_back(a);
    tc.crc32(f.crc32);
    tcs.push_back(tc);
  }
  runtime::DdsOptions dds;
  dds.domain_id = runtime::EffectiveDomainId(sc);   // SATSIM_DOMAIN_ID overrides the scenario's
  dds.participant_name = "satsim-ground-uplink";
  dds.discovery = sc.dds.discovery;
  dds.server_host = sc.dds.server_host;
  dds.server_port = sc.dds.server_port;
  dds.identity_dir = identity;   // (else $SATSIM_IDENTITY; docs/security.md)
  dds.fleet = sc.fleet();   // (its writers shared: they meet every spacecraft's readers)
  if (run_id.empty()) {
    if (const char* env = std::getenv("SATSIM_RUN_ID"); env && *env) run_id = env;
  }
  if (run_id.empty()) {
    run_id = FindRun(dds, sc.name, std::min(timeout_s, 10.0));
    std::printf("uplink: found run %s of %s on domain %d\n", run_id.c_str(), sc.name.c_str(), dds.domain_id);
  }
  dds.run_id = run_id;
  runtime::DdsBus bus(dds);
  Answers sink;
  std::unique_ptr<runtime::BusReader> reader, status_reader;
  std::unique_ptr<runtime::BusWriter> writer;
  // Immediate delivery (--immediate): the station refuses, rather than queues, what it cannot send at once.
  const char* uplink_topic = immediate ? topics::kGroundUplinkImmediate : topics::kGroundUplink;
  try {
    reader = bus.CreateReader(topics::kTelecommandAck, runtime::MessageTraits<msg::TelecommandAck>::Ops(),
                              runtime::QosKind::kCommand, &sink.acks);
    status_reader = bus.CreateReader(topics::kGroundUplinkStatus, runtime::MessageTraits<msg::UplinkStatus>::Ops(),
                                     runtime::QosKind::kCommand, &sink.statuses);
    writer = bus.CreateWriter(uplink_topic, runtime::MessageTraits<msg::Telecommand>::Ops(), runtime::QosKind::kCommand);
  } catch (const std::exception& e) {
    // A secured domain's access control: this identity (the observer's, say) may not uplink.
    std::fprintf(stderr, "satsim-ground uplink: cannot reach the FSW: %s\n", e.what());
    return 2;
  }
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  const auto all_matched = [&] { return writer->matched() >= 1 && reader->matched() >= 1 && status_reader->matched() >= 1; };
  while (!all_matched() && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!all_matched()) {
    std::fprintf(stderr, "satsim-ground uplink: no ground station and FSW answer in run %s on domain %d within %.0f s "
                 "(%s on %s, acks on %s): is a simulation of %s running?\n", run_id.c_str(), dds.domain_id, timeout_s,
                 writer->matched() < 1 ? "nobody reads" : "somebody reads", uplink_topic, topics::kTelecommandAck,
                 sc.file.c_str());
    if (bus.identity().empty()) {
      std::fprintf(stderr, "satsim-ground uplink: (a secured run, docs/security.md, answers only an authenticated "
                           "operator: --identity DIR/operator)\n");
    }
    return 2;
  }
  std::printf("uplink: %zu telecommands of %s to %s (domain %d)\n", tcs.size(), plan_path.c_str(), sc.name.c_str(),
              dds.domain_id);
  for (auto& tc : tcs) writer->Write(&tc);
  writer->Flush(5.0);
  // The first answer for each number is its ACK or NACK; with --wait-executed also its execution.
  std::map<uint32_t, int> state;   // 0 waiting, 1 accepted, 2 refused, 3 executed, 4 not executable
  for (const auto& tc : tcs) state[tc.sequence_number()] = 0;
  size_t seen = 0;
  int refused = 0;
  auto done = [&]() {
    for (const auto& [seq, st] : state) {
      if (st == 0 || (wait_executed && st == 1)) return false;
    }
    return true;
  };
  std::unique_lock<std::mutex> lock(sink.mutex);
  while (!done()) {
    // (With the predicate: answers that came before the first wait, or while the last ones were printed, are
    // not waited for again: without it an uplink whose ACKs all came at once sat out its whole timeout.)
    if (!sink.cv.wait_until(lock, deadline, [&] { return seen < sink.all.size(); })) break;
    for (; seen < sink.all.size(); ++seen) {
      const Answer& answer = sink.all[seen];
      const uint32_t sequence = answer.from_station ? answer.status.sequence_number() : answer.ack.sequence_number();
      // (A fleet numbers each spacecraft's telecommands on its own: another spacecraft's answer is not ours.)
      if ((answer.from_station ? answer.status.spacecraft_id() : answer.ack.spacecraft_id()) != sc.spacecraft_id) continue;
      auto it = state.find(sequence);
      if (it == state.end()) continue;
      const char* name = "";
      for (const auto& tc : tcs) {
        if (tc.sequence_number() == sequence) name = link::TcName(static_cast<int32_t>(tc.command()));
      }
      if (answer.from_station) {
        const msg::UplinkStatus& u = answer.status;
        const double t = u.header().sim_time_ns() * 1e-9;
        switch (u.disposition()) {
          case msg::UPLINK_QUEUED:
            if (u.next_contact_ns() >= 0) {
              std::printf("  #%-6u %-14s waits at the ground station (t = %.1f s) for the next contact, at t = %.1f s\n",
                          sequence, name, t, u.next_contact_ns() * 1e-9);
            } else {
              std::printf("  #%-6u %-14s waits at the ground station (t = %.1f s) for a contact (none scheduled yet)\n",
                          sequence, name, t);
            }
            break;
          case msg::UPLINK_SENT:
            std::printf("  #%-6u %-14s sent to the spacecraft at t = %.1f s\n", sequence, name, t);
            break;
          case msg::UPLINK_REFUSED:
          case msg::UPLINK_EXPIRED:
            if (it->second == 0) {
              it->second = 2;
              ++refused;
            }
            std::printf("  #%-6u %-14s %s by the ground station at t = %.1f s: %s\n", sequence, name,
                        u.disposition() == msg::UPLINK_REFUSED ? "refused" : "expired", t, u.reason().c_str());
            break;
        }
        continue;
      }
      const msg::TelecommandAck& a = answer.ack;
      if (a.executed()) {
        it->second = 3;
        std::printf("  #%-6u %-14s executed at t = %.1f s\n", a.sequence_number(), name, a.header().sim_time_ns() * 1e-9);
      } else if (!a.accepted()) {
        if (it->second != 2) ++refused;
        it->second = 2;
        std::printf("  #%-6u %-14s NACK: %s\n", a.sequence_number(), name, a.reason().c_str());
      } else if (a.reason().size() > 0) {
        it->second = 4;
        std::printf("  #%-6u %-14s accepted, not executed: %s\n", a.sequence_number(), name, a.reason().c_str());
      } else if (it->second == 0) {
        it->second = 1;
        std::printf("  #%-6u %-14s ACK (received at t = %.1f s)\n", a.sequence_number(), name,
                    a.header().sim_time_ns() * 1e-9);
      }
    }
  }
  int missing = 0;
  for (const auto& [seq, st] : state) missing += st == 0 || (wait_executed && st == 1);
  if (missing) {
    std::printf("uplink: %d telecommands without %s within %.0f s (has the run ended?)\n", missing,
                wait_executed ? "an execution report" : "an answer", timeout_s);
    return 2;
  }
  std::printf("uplink: %zu accepted, %d refused\n", tcs.size() - refused, refused);
  return refused ? 1 : 0;
}

// The scenario's CCSDS ground link (its single ccsds_link node): APID, ports, TAI - UTC.
// "127.0.0.1:PORT" or "PORT": the port; any other host is refused (the link is loopback only).
int LoopbackPort(const std::string& address, const char* option) {
  std::string port = address;
  if (const size_t colon = address.rfind(':'); colon != std::string::npos) {
    if (address.substr(0, colon) != "127.0.0.1") {
      throw std::runtime_error(std::string(option) + " " + address + ": the ground link is loopback only (127.0.0.1:PORT)");
    }
    port = address.substr(colon + 1);
  }
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end || p < 1 || p > 65535) throw std::runtime_error(std::string(option) + " " + address + ": not a port in 1..65535");
  return static_cast<int>(p);
}

// `uplink --ccsds`: the plan as TC(11,4)s of TC(128,x) activities, and the answers.
int UplinkCcsds(const std::string& plan_path, std::string scenario_path, const std::string& address, int tm_port,
                bool wait_executed, double timeout_s) {
  const ground::PlanFile plan = LoadPlan(plan_path, scenario_path);
  const runtime::Scenario sc = LoadSingleSpacecraft(scenario_path);
  nodes::CcsdsLinkEnds ends = nodes::FindCcsdsLink(sc);
  if (!address.empty()) ends.tc_port = LoopbackPort(address, "--ccsds");
  if (tm_port > 0) ends.tm_port = tm_port;
  const astro::Epoch epoch = astro::Epoch::FromIsoUtc(sc.epoch_utc);
  // Activities: each telecommand a TC(128,x) packet with start and completion reports asked, released at its
  // time; at most 1,000 in one TC(11,4) (29 octets each at most 61 with SET_ATTITUDE: within 65,536).
  struct Request {
    uint32_t id;
    std::string what;
    int state = 0;   // 0 waiting, 1 accepted, 2 refused, 3 done
  };
  std::vector<std::vector<uint8_t>> packets;
  std::map<uint32_t, Request> outer, inner;
  uint16_t count = 0;
  auto tai_of = [&](int64_t t_ns) { return link::TaiSecondsOf(epoch.UnixTimeNs(t_ns), ends.leap_seconds); };
  for (const link::ActivityUplink& u :
       link::EncodeActivityUplinks(plan.telecommands, ends.apid, 1, &count, tai_of, link::kAckStart | link::kAckCompletion)) {
    packets.push_back(u.packet);
    outer[u.request_id] = {u.request_id, "TC(11,4) of " + std::to_string(u.frames.size()) + " activities"};
    for (size_t k = 0; k < u.frames.size(); ++k) {
      const auto& f = plan.telecommands[u.frames[k]];
      char what[96];
      std::snprintf(what, sizeof what, "%s at t = %.1f s", link::TcName(f.command), f.exec_time_ns * 1e-9);
      inner[u.activity_requests[k]] = {u.activity_requests[k], what};
    }
  }
  link::LoopbackUdp udp;
  udp.Open(ends.tm_port, ends.tc_port, "--tm-port");
  std::printf("uplink: %zu telecommands of %s as %zu TC(11,4) to APID %u on 127.0.0.1:%d (TM on 127.0.0.1:%d)\n",
              plan.telecommands.size(), plan_path.c_str(), packets.size(), ends.apid, ends.tc_port, ends.tm_port);
  for (const auto& p : packets) {
    if (!udp.Send(p)) throw std::runtime_error("cannot send to 127.0.0.1:" + std::to_string(ends.tc_port));
  }
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  auto done = [&]() {
    for (const auto& [id, r] : outer) {
      if (r.state == 0 || r.state == 1) return false;
    }
    if (!wait_executed) return true;
    for (const auto& [id, r] : inner) {
      if (r.state == 0) return false;
    }
    return true;
  };
  int refused = 0, failed = 0;
  std::vector<uint8_t> d;
  while (!done() && Clock::now() < deadline) {
    if (!udp.Receive(d, 200)) continue;
    const link::TmCheck t = link::CheckTm(d.data(), d.size());
    if (!t.ok) {
      std::printf("  bad TM: %s\n", t.reason.c_str());
      continue;
    }
    if (t.packet.apid != ends.apid) continue;
    if (t.packet.service != link::kServiceVerification && t.packet.service != link::kServiceEvent) continue;
    std::printf("  %s\n", link::DescribeTm(t.packet).c_str());
    if (t.packet.service != link::kServiceVerification || t.packet.source_data.size() < 4) continue;
    const uint32_t id = link::RequestIdOf(t.packet.source_data.data());
    const bool failure = t.packet.subtype % 2 == 0;
    if (auto it = outer.find(id); it != outer.end()) {
      if (failure) {
        if (it->second.state != 2) ++refused;
        it->second.state = 2;
      } else {
        it->second.state = t.packet.subtype == 7 ? 3 : std::max(it->second.state, 1);
      }
    } else if (auto jt = inner.find(id); jt != inner.end()) {
      if (failure) ++failed;
      if (failure || t.packet.subtype == 7) jt->second.state = 3;
    }
  }
  if (!done()) {
    int missing = 0;
    for (const auto& [id, r] : outer) missing += r.state == 0 || r.state == 1;
    if (wait_executed) {
      for (const auto& [id, r] : inner) missing += r.state == 0;
    }
    std::printf("uplink: %d requests without %s within %.0f s (is a simulation of %s with its ground link running?)\n",
                missing, wait_executed ? "an execution report" : "a completion report", timeout_s, sc.file.c_str());
    return 2;
  }
  std::printf("uplink: %zu TC(11,4) accepted, %d refused%s\n", outer.size() - refused, refused,
              wait_executed ? (", " + std::to_string(failed) + " activities failed").c_str() : "");
  return refused || failed ? 1 : 0;
}

// `tm`: every TM packet on the port, decoded.
int TmMonitor(int port, long count, double timeout_s) {
  link::LoopbackUdp udp;
  udp.Open(port, 9, "--port");
  std::printf("tm: listening on 127.0.0.1:%d\n", port);
  std::fflush(stdout);
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s > 0 ? timeout_s : 1e9);
  long seen = 0;
  std::vector<uint8_t> d;
  while ((count == 0 || seen < count) && Clock::now() < deadline) {
    if (!udp.Receive(d, 200)) continue;
    const link::TmCheck t = link::CheckTm(d.data(), d.size());
    std::printf("%s\n", t.ok ? link::DescribeTm(t.packet).c_str() : ("bad TM: " + t.reason).c_str());
    std::fflush(stdout);
    ++seen;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "mdb") == 0) {
    CLI::App app{"satsim-ground mdb"};
    std::string out, cosmos;
    auto* m = app.add_subcommand("mdb", "the ground link's XTCE mission database (and OpenC3 COSMOS plugin), from link/pus.h's tables");
    m->add_option("--out", out, "the file to write (default: standard output)");
    m->add_option("--cosmos", cosmos, "also write the OpenC3 COSMOS plugin into this directory (groundstation/cosmos)");
    CLI11_PARSE(app, argc, argv);
    if (!cosmos.empty()) {
      try {
        for (const link::CosmosFile& f : link::CosmosPlugin()) {
          const std::string path = cosmos + "/" + f.path;
          std::filesystem::create_directories(std::filesystem::path(path).parent_path());
          runtime::WriteFileAtomically(path, f.text);
          std::printf("COSMOS plugin file written: %s (%zu octets)\n", path.c_str(), f.text.size());
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "satsim-ground mdb --cosmos %s: %s\n", cosmos.c_str(), e.what());
        return 2;
      }
      if (out.empty()) return 0;
    }
    const std::string xml = link::MissionDatabaseXtce();
    if (out.empty()) {
      std::fwrite(xml.data(), 1, xml.size(), stdout);
      return std::fflush(stdout) == 0 ? 0 : 2;
    }
    try {
      runtime::WriteFileAtomically(out, xml);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "satsim-ground mdb: %s\n", e.what());
      return 2;
    }
    std::printf("mission database written: %s (%zu octets)\n", out.c_str(), xml.size());
    return 0;
  }
  if (argc >= 2 && std::strcmp(argv[1], "tm") == 0) {
    CLI::App app{"satsim-ground tm"};
    std::string scenario;
    int port = 0;
    long count = 0;
    double timeout_s = 0;
    auto* t = app.add_subcommand("tm", "print the ground link's TM packets as they come, decoded (docs/ground-link.md)");
    t->add_option("--scenario", scenario, "the scenario whose ccsds_link's tm_port to listen on");
    t->add_option("--port", port, "the TM port (default: the scenario's, else 10015)")->check(CLI::Range(1, 65535));
    t->add_option("--count", count, "stop after this many packets (0: never)")->check(CLI::Range(0L, 1000000000L));
    t->add_option("--timeout-s", timeout_s, "stop after this many seconds (0: never)")->check(CLI::Range(0.0, 1e7));
    CLI11_PARSE(app, argc, argv);
    try {
      if (port == 0) port = scenario.empty() ? link::kDefaultTmPort : nodes::FindCcsdsLink(LoadSingleSpacecraft(scenario)).tm_port;
      return TmMonitor(port, count, timeout_s);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "satsim-ground tm: %s\n", e.what());
      return 2;
    }
  }
  if (argc >= 2 && std::strcmp(argv[1], "uplink") == 0) {
    CLI::App app{"satsim-ground uplink"};
    std::string plan, scenario;
    bool wait_executed = false;
    double timeout_s = 60;
    auto* u = app.add_subcommand("uplink", "send a plan's telecommands to a running simulation and report the ACKs");
    u->add_option("--spacecraft", g_spacecraft, "a fleet's spacecraft, by name (docs/scenario.md)");
    u->add_option("plan", plan, "the plan (JSON, from satsim-ground plan)")->required();
    u->add_option("--scenario", scenario, "the running simulation's scenario (default: the one the plan names)");
    u->add_flag("--wait-executed", wait_executed, "also wait until every accepted telecommand has been executed");
    bool immediate = false;
    u->add_flag("--immediate", immediate,
                "immediate delivery: a telecommand whose spacecraft is not in contact when the ground station reads it "
                "is refused with the reason (and its next contact), not queued for that contact (docs/ground.md)");
    u->add_option("--timeout-s", timeout_s, "wall time to wait for the simulation and its answers")->check(CLI::Range(1.0, 86400.0));
    std::string run_id;
    u->add_option("--run-id", run_id,
                  "the run to send to (default: $SATSIM_RUN_ID, else the one run of the scenario found on the domain)");
    std::string identity;
    u->add_option("--identity", identity,
                  "a secured run (docs/security.md): the operator's identity folder (default: $SATSIM_IDENTITY)");
    std::string ccsds;
    auto* ccsds_opt = u->add_option("--ccsds", ccsds,
                                    "through the scenario's CCSDS ground link as PUS-C TC(11,4) (docs/ground-link.md); "
                                    "optionally 127.0.0.1:PORT of its TC port")
                          ->expected(0, 1);
    int tm_port = 0;
    u->add_option("--tm-port", tm_port, "with --ccsds: the port to hear the TM on (default: the link's tm_port)")
        ->check(CLI::Range(1, 65535));
    CLI11_PARSE(app, argc, argv);
    try {
      if (ccsds_opt->count() > 0) {
        if (!identity.empty() || !run_id.empty() || immediate) {
          throw std::runtime_error("--identity, --run-id and --immediate are DDS options; --ccsds speaks UDP");
        }
        return UplinkCcsds(plan, scenario, ccsds, tm_port, wait_executed, timeout_s);
      }
      return Uplink(plan, scenario, wait_executed, immediate, timeout_s, run_id, identity);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "satsim-ground: %s\n", e.what());
      return 2;
    }
  }
  if (argc >= 2 && std::strcmp(argv[1], "plan") == 0) {
    CLI::App app{"satsim-ground plan"};
    std::string scenario, out = "plan.json";
    Overrides over;
    double t0 = 0, t1 = 90 * 86400;
    uint32_t first_sequence = 1;
    auto* p = app.add_subcommand("plan", "the correction plan of [--from, --to] as telecommands");
    p->add_option("--spacecraft", g_spacecraft, "a fleet's spacecraft, by name (docs/scenario.md)");
    p->add_option("scenario", scenario)->required();
    p->add_option("--from", t0, "start [s of sim time]")->required();
    p->add_option("--to", t1, "end [s of sim time]")->required();
    p->add_option("--out", out, "the plan (JSON)")->required();
    p->add_option("--first-sequence", first_sequence, "sequence number of the first telecommand");
    over.Add(p);
    CLI11_PARSE(app, argc, argv);
    try {
      const nodes::MaintenanceSetup m = over.Apply(scenario);
      return Plan(scenario, t0, t1, out, m.config, first_sequence, m.settle);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "satsim-ground: %s\n", e.what());
      return 2;
    }
  }
  if (argc >= 2 && std::strcmp(argv[1], "maintain") == 0) {
    CLI::App app{"satsim-ground maintain"};
    std::string scenario, out = "out/maintenance", mode = "all";
    Overrides over;
    double years = 1;
    auto* m = app.add_subcommand("maintain", "the planner closed on a propagated orbit (no DDS)");
    m->add_option("--spacecraft", g_spacecraft, "a fleet's spacecraft, by name (docs/scenario.md)");
    m->add_option("scenario", scenario)->required();
    m->add_option("--years", years);
    m->add_option("--cycle-days", over.cycle_days, "planning cycle (default: the scenario's ground station, else 14)");
    over.Add(m);
    m->add_option("--planner", mode, "paper, naive, none (no corrections) or all (the three, and the figure)")
        ->check(CLI::IsMember({"paper", "naive", "none", "all"}));
    m->add_option("--out", out);
    CLI11_PARSE(app, argc, argv);
    try {
      const nodes::MaintenanceSetup setup = over.Apply(scenario);
      const ground::MaintenanceConfig& cfg = setup.config;
      const double cycle_days = setup.cycle / 86400;
      if (mode != "all") return Maintain(scenario, out, cfg, years, cycle_days, mode);
      for (const char* m : {"none", "naive", "paper"}) Maintain(scenario, out, cfg, years, cycle_days, m);
      CreateFolder(out + "/plots");
      const std::string gp = std::string(SATSIM_GROUND_PLOTS) + "/maintenance.gp";
      const std::string vars = "dir='" + fs::absolute(out).string() + "'; hp_min=" + std::to_string(cfg.hp_min_km) +
                               "; hp_max=" + std::to_string(cfg.hp_max_km) + "; raan_max=" +
                               std::to_string(cfg.raan_dev_max_deg);
      const pid_t pid = fork();
      if (pid == 0) {
        execl("/usr/bin/gnuplot", "gnuplot", "-e", vars.c_str(), gp.c_str(), static_cast<char*>(nullptr));
        _exit(127);
      }
      int status = 0;
      waitpid(pid, &status, 0);
      std::printf("  figures: %s/plots/fig7_14_maintenance.png%s\n", out.c_str(),
                  WIFEXITED(status) && WEXITSTATUS(status) == 0 ? "" : " (gnuplot failed)");
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "satsim-ground: %s\n", e.what());
      return 2;
    }
  }
  if (argc < 2 || std::strcmp(argv[1], "allowed") != 0) return NodeProcessMain(argc, argv);
  CLI::App app{"satsim-ground: paper 002's ground-station planner"};
  std::string scenario, out = "out/allowed_orbits";
  ground::AllowedSeriesOptions opt;
  double apo = 20, peri = 10, psi = 30, delta = 0;
  auto* allowed = app.add_subcommand("allowed", "the allowed-orbit series (paper 002, figure 6)");
  allowed->add_option("--spacecraft", g_spacecraft, "a fleet's spacecraft, by name (docs/scenario.md)");
  allowed->add_option("scenario", scenario, "scenario YAML (its plant's orbit and the epoch)")->required();
  allowed->add_option("--years", opt.years, "length of the series")->check(CLI::Range(0.01, 30.0));
  allowed->add_option("--out", out, "output folder");
  allowed->add_option("--apogee-window-deg", apo, "half width of the apogee window [deg of true anomaly]")
      ->check(CLI::Range(0.0, 90.0));
  allowed->add_option("--perigee-window-deg", peri, "half width of the perigee window [deg]")->check(CLI::Range(0.0, 90.0));
  allowed->add_option("--psi-deg", psi, "limit angle between the Sun and the body X-Y plane [deg]")->check(CLI::Range(0.0, 90.0));
  allowed->add_option("--delta-deg", delta, "margin of the Sun-Y limit: angle <= 90 - delta [deg]")->check(CLI::Range(0.0, 90.0));
  CLI11_PARSE(app, argc, argv);
  opt.windows = {apo * kDeg, peri * kDeg};
  opt.limits = {delta * kDeg, psi * kDeg};
  try {
    return Allowed(scenario, out, opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim-ground: %s\n", e.what());
    return 2;
  }
}
