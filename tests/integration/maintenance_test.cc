// Paper 002's orbit maintenance closed over DDS (scenarios/molniya_maintenance.yaml): every process
// separate, a year in lockstep; its result against the library's loop without DDS (the same planner: the
// same burns), against the same run wired in one process (the same truth, bit for bit), and an operator's
// plan uplinked into a running simulation (ACKs, executions, a repeat refused).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "harness.h"

using namespace satsim::test;

namespace {

void ExpectMetricNames(const nlohmann::json& m) {
  for (const char* k : {"allowed_orbit_fraction", "hp_min_km", "hp_max_km", "hp_bounds_km", "raan_dev_max_deg",
                        "raan_bounds_deg", "bound_violations", "burns", "total_dv_mps", "propellant_kg",
                        "sun_constraint_violations", "uncontrolled_hp_drift_km"}) {
    EXPECT_TRUE(m.contains(k)) << "summary.json lacks metric " << k;
  }
}

}  // namespace

TEST(Maintenance, ClosedLoopOverDdsKeepsTheOrbitLikeTheLibraryLoopAndLikeOneProcess) {
  const std::string dir = TestDir("maintenance_loop");
  const std::string scenario = SourceDir() + "/scenarios/molniya_maintenance.yaml";
  const Result r = RunSatsim({"run", scenario, "--out", dir + "/dds"}, 77, dir + "/dds.txt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = ReadJson(dir + "/dds/summary.json");
  const auto& m = s["metrics"];
  ExpectMetricNames(m);
  // The bounds held all year, the Sun limits during every burn interval, every telecommand accepted and run.
  EXPECT_EQ(m["bound_violations"], 0);
  EXPECT_EQ(m["sun_constraint_violations"], 0);
  EXPECT_GT(m["sun_constraint_checks"].get<int>(), 100);
  EXPECT_GE(m["burns"].get<int>(), 2);
  EXPECT_EQ(m["ground_nacks"], 0);
  EXPECT_EQ(m["fsw_tc_executed"], m["ground_telecommands_sent"]);
  EXPECT_EQ(m["fsw_tc_execution_failures"], 0);
  EXPECT_GT(m["hp_min_km"].get<double>(), m["hp_bounds_km"][0].get<double>());
  EXPECT_LT(m["hp_max_km"].get<double>(), m["hp_bounds_km"][1].get<double>());
  // Without corrections the same year leaves the band (the corrections did something).
  EXPECT_GT(m["uncontrolled_bound_violations"].get<int>(), 100);
  EXPECT_GT(m["uncontrolled_hp_drift_km"].get<double>(), 100);
  const double fraction = m["allowed_orbit_fraction"];
  EXPECT_GT(fraction, 0.3);   // paper 002: 30-70 %
  EXPECT_LT(fraction, 0.7);
  // The library's loop (the same planner on a propagated truth, no DDS): the same burns.
  EXPECT_EQ(m["burns"], m["library_burns"]);
  EXPECT_NEAR(m["total_dv_mps"].get<double>(), m["library_total_dv_mps"].get<double>(),
              1e-3 * m["library_total_dv_mps"].get<double>());
  EXPECT_NEAR(m["propellant_kg"].get<double>(), m["library_propellant_kg"].get<double>(),
              1e-3 * m["library_propellant_kg"].get<double>());
  EXPECT_NEAR(m["hp_min_km"].get<double>(), m["library_hp_min_km"].get<double>(), 1.0);
  EXPECT_NEAR(m["hp_max_km"].get<double>(), m["library_hp_max_km"].get<double>(), 1.0);
  EXPECT_NEAR(m["raan_dev_max_deg"].get<double>(), m["library_raan_dev_max_deg"].get<double>(), 0.01);
  // The thruster's own accounting, the truth's mass and the FSW's commands agree.
  EXPECT_NEAR(m["thruster_propellant_used_kg"].get<double>(), m["propellant_kg"].get<double>(), 1e-6);
  EXPECT_NEAR(m["thruster_on_time_s"].get<double>(), m["fsw_commanded_burn_time_s"].get<double>(), 1e-3);
  // Long steps: the hours of a year plus the burns' minutes and the telecommands' times, nothing more.
  EXPECT_LT(s["steps"].get<int>(), 8767 + 1000);
  EXPECT_TRUE(std::filesystem::exists(dir + "/dds/plots/fig7_14_maintenance.png"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/dds/record.db"));

  // The figures again from the recording (`satsim plot`): the evaluator fed by a replay of the others
  // gives every metric of the run.
  const Result plot = RunSatsim({"plot", dir + "/dds"}, 77, dir + "/plot.txt");
  ASSERT_EQ(plot.exit_code, 0) << plot.output;
  EXPECT_NE(plot.output.find("equal to the run's summary.json"), std::string::npos) << plot.output;
  EXPECT_EQ(plot.output.find("(the run's summary.json:"), std::string::npos) << plot.output;

  // Wired in one process: the same truth, bit for bit.
  const Result in = RunSatsim({"run", scenario, "--inprocess", "--no-record", "--no-plots", "--out", dir + "/inprocess"}, 77,
                              dir + "/inprocess.txt");
  ASSERT_EQ(in.exit_code, 0) << in.output;
  EXPECT_EQ(ReadFile(dir + "/dds/truth.csv"), ReadFile(dir + "/inprocess/truth.csv"));
  EXPECT_EQ(ReadFile(dir + "/dds/maintenance_orbits.csv"), ReadFile(dir + "/inprocess/maintenance_orbits.csv"));
}

TEST(Maintenance, OperatorPlanUplinkedIntoARunningSimulationIsAckedExecutedAndARepeatRefused) {
  const std::string dir = TestDir("maintenance_uplink");
  // No autonomous planning; 210 days (the plan's burns are on days 180..208), the plant's steps 400 s (some 45,000
  // steps). At most 300,000 sim seconds per wall second (runtime.max_speed): the run lasts at least 60 s, which
  // outlasts both uplinks (~6 s each). (Without the limit a fast machine ran it in 8 s, and under load the repeat
  // found the run ending; earlier, CI saw the repeat find no run because the first uplink had sat out its whole
  // 60 s timeout, its ACKs all come before it first waited: satsim-ground now waits with a predicate.)
  const std::string scenario = ScenarioVariant("scenarios/molniya_maintenance.yaml", dir + "/scenario.yaml", [](YAML::Node& root) {
    root["scenario"]["duration_s"] = 210 * 86400;
    NodeNamed(root, "ground")["planner"] = "none";
    NodeNamed(root, "evaluator")["compare_with_library"] = false;
    NodeNamed(root, "plant")["max_step_s"] = 400;
    root["runtime"]["max_speed"] = 300000;
    root["scenario"]["plots"] = YAML::Node(YAML::NodeType::Sequence);
  });
  // The plan: the burns of days 180..208 of the uncorrected orbit, numbered from 100.
  Launcher p({"plan", scenario, "--from", "15552000", "--to", "18000000", "--first-sequence", "100", "--out",
              dir + "/plan.json"},
             78, dir + "/plan.txt", "satsim-ground");
  ASSERT_EQ(p.Wait(120).exit_code, 0);
  const auto plan = ReadJson(dir + "/plan.json");
  const size_t n = plan["telecommands"].size();
  ASSERT_GE(n, 3u);

  Launcher run({"run", scenario, "--no-record", "--out", dir + "/run"}, 78, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(dir + "/run", 1, 60));
  Launcher up({"uplink", dir + "/plan.json", "--timeout-s", "60"}, 78, dir + "/uplink.txt", "satsim-ground");
  const Result u = up.Wait(120);
  ASSERT_EQ(u.exit_code, 0) << u.output;
  EXPECT_NE(u.output.find(std::to_string(n) + " accepted, 0 refused"), std::string::npos) << u.output;
  EXPECT_NE(u.output.find("sent to the spacecraft at t = "), std::string::npos) << u.output;   // the station's word
  // The same plan again: every number is not above the last accepted one: refused, named, nothing changed.
  Launcher again({"uplink", dir + "/plan.json", "--timeout-s", "60"}, 78, dir + "/again.txt", "satsim-ground");
  const Result a = again.Wait(120);
  EXPECT_EQ(a.exit_code, 1) << a.output;
  EXPECT_NE(a.output.find("NACK"), std::string::npos) << a.output;
  EXPECT_NE(a.output.find("sequence_number"), std::string::npos) << a.output;
  const Result rr = run.Wait(600);
  ASSERT_EQ(rr.exit_code, 0) << rr.output;
  const auto m = ReadJson(dir + "/run/summary.json")["metrics"];
  EXPECT_EQ(m["ground_telecommands_relayed"].get<size_t>(), 2 * n);
  EXPECT_EQ(m["fsw_tc_accepted"].get<size_t>(), n);
  EXPECT_EQ(m["fsw_tc_rejected"].get<size_t>(), n);
  EXPECT_EQ(m["fsw_tc_executed"].get<size_t>(), n);
  EXPECT_EQ(m["burns"].get<size_t>(), plan["burns"].size());
  EXPECT_EQ(m["sun_constraint_violations"], 0);
  // The burns did what the plan said (its orbit and this run's are the same uncorrected orbit up to then).
  EXPECT_NEAR(m["propellant_kg"].get<double>(), plan["propellant_kg"].get<double>(), 1e-3 * plan["propellant_kg"].get<double>());
  EXPECT_NEAR(m["total_dv_mps"].get<double>(), plan["total_dv_mps"].get<double>(), 2e-3 * plan["total_dv_mps"].get<double>());
}

// Immediate delivery (docs/ground.md): a ground station that is a place (Shchelkovo), the spacecraft at
// molniya_maintenance's phase (below the mask for the first ~2.35 h), paced so that the uplink certainly
// arrives out of contact: `satsim-ground uplink --immediate` is refused by the station with the reason and
// the next contact, exits 1, and nothing reaches the FSW (the queued case: KindGroundStation.APlace…).
TEST(Maintenance, AnImmediateUplinkOutOfContactIsRefusedNamingTheNextContact) {
  const std::string dir = TestDir("maintenance_immediate");
  const std::string scenario = ScenarioVariant("scenarios/molniya_maintenance.yaml", dir + "/scenario.yaml", [](YAML::Node& root) {
    root["scenario"]["duration_s"] = 3 * 3600;
    root["scenario"]["plots"] = YAML::Node(YAML::NodeType::Sequence);
    root["runtime"]["mode"] = "paced";
    root["runtime"]["pace"] = 600;
    root["runtime"]["paced_step_s"] = 10;
    YAML::Node g = NodeNamed(root, "ground");
    g["planner"] = "none";
    g["operator_poll_s"] = 60;   // (the station reads the operator every minute, not only at its contacts)
    g["site"]["latitude_deg"] = 55.9;
    g["site"]["longitude_deg"] = 38.0;
    g["site"]["height_m"] = 150;
    g["site"]["elevation_mask_deg"] = 10;
    NodeNamed(root, "evaluator")["compare_with_library"] = false;
  });
  Launcher p({"plan", scenario, "--from", "15552000", "--to", "18000000", "--first-sequence", "100", "--out",
              dir + "/plan.json"},
             82, dir + "/plan.txt", "satsim-ground");
  ASSERT_EQ(p.Wait(120).exit_code, 0);
  const size_t n = ReadJson(dir + "/plan.json")["telecommands"].size();
  ASSERT_GE(n, 1u);
  Launcher run({"run", scenario, "--no-record", "--out", dir + "/run"}, 82, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(dir + "/run", 1, 60));
  Launcher up({"uplink", dir + "/plan.json", "--immediate", "--timeout-s", "30"}, 82, dir + "/uplink.txt", "satsim-ground");
  const Result u = up.Wait(60);
  EXPECT_EQ(u.exit_code, 1) << u.output;
  EXPECT_NE(u.output.find("refused by the ground station at t = "), std::string::npos) << u.output;
  EXPECT_NE(u.output.find("is not in contact at t = "), std::string::npos) << u.output;
  EXPECT_NE(u.output.find("its next contact starts at t = "), std::string::npos) << u.output;
  EXPECT_NE(u.output.find("0 accepted, " + std::to_string(n) + " refused"), std::string::npos) << u.output;
  const Result rr = run.Wait(120);
  ASSERT_EQ(rr.exit_code, 0) << rr.output;
  const auto m = ReadJson(dir + "/run/summary.json")["metrics"];
  EXPECT_EQ(m["ground_telecommands_refused_not_in_contact"].get<size_t>(), n);
  EXPECT_EQ(m["ground_telecommands_relayed"].get<size_t>(), 0u);
  EXPECT_EQ(m["fsw_tc_accepted"].get<size_t>() + m["fsw_tc_rejected"].get<size_t>(), 0u);   // nothing reached the FSW
  const std::string csv = ReadFile(dir + "/run/uplinks.csv");
  size_t refused_rows = 0;
  for (size_t at = csv.find(",refused\n"); at != std::string::npos; at = csv.find(",refused\n", at + 1)) ++refused_rows;
  EXPECT_EQ(refused_rows, n);
}
