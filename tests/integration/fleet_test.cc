// Several spacecraft (docs/scenario.md, "Several spacecraft"): scenarios/safe_mode_fleet.yaml, eight paper-000
// spacecraft in one run. sat1 is exactly scenarios/safe_mode_sso.yaml's spacecraft: same truth, same metrics. The
// fleet distributed (12 processes) gives the fleet in one process bit for bit; the recording knows each
// spacecraft (satsim info, satsim-export --spacecraft).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "harness.h"

using namespace satsim::test;

namespace {

const char* kSpacecraft[] = {"sat1", "sat2", "sat3", "sat4", "sat5", "sat6", "sat7", "sat8"};

// The fleet cut to `duration_s`, without its figures (the variant lives in the test's folder).
std::string FleetCut(const std::string& dir, double duration_s) {
  return ScenarioVariant("scenarios/safe_mode_fleet.yaml", dir + "/fleet_cut.yaml", [&](YAML::Node& r) {
    r["scenario"]["duration_s"] = duration_s;
    r["scenario"].remove("plots");
    r["scenario"].remove("fleet_plots");
  });
}

std::vector<std::vector<std::string>> Csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

}  // namespace

TEST(FleetReference, Sat1OfTheFleetIsSafeModeSsoAndEverySpacecraftHasItsFigures) {
  const std::string dir = TestDir("fleet_sso");
  const Result f = RunSatsim({"run", SourceDir() + "/scenarios/safe_mode_fleet.yaml", "--out", dir + "/fleet",
                              "--inprocess"}, 73, dir + "/fleet.txt");
  ExpectCompleted(f, dir + "/fleet");
  const Result s = RunSatsim({"run", SourceDir() + "/scenarios/safe_mode_sso.yaml", "--out", dir + "/sso", "--inprocess",
                              "--no-plots"}, 73, dir + "/sso.txt");
  ExpectCompleted(s, dir + "/sso");
  const std::string sso_truth = ReadFile(dir + "/sso/truth.csv");
  ASSERT_GT(sso_truth.size(), 1000000u);
  EXPECT_TRUE(ReadFile(dir + "/fleet/sat1/truth.csv") == sso_truth);
  const auto fleet = ReadJson(dir + "/fleet/summary.json");
  const auto sso = ReadJson(dir + "/sso/summary.json");
  EXPECT_EQ(fleet["metrics_by_spacecraft"]["sat1"], sso["metrics"]);
  EXPECT_EQ(fleet["metrics"]["spacecraft"], 8);
  // Every spacecraft: the single spacecraft's metric names, its own values, the paper's outcome, its figures.
  for (const char* c : kSpacecraft) {
    SCOPED_TRACE(c);
    const auto& m = fleet["metrics_by_spacecraft"][c];
    ASSERT_TRUE(m.is_object());
    for (auto& [k, v] : sso["metrics"].items()) {
      // (The plant reports a relative drift of the rotational energy, or its change when it starts at rest as sat1.)
      if (k == "rotational_energy_change_J" && m.contains("rotational_energy_rel_drift")) continue;
      EXPECT_TRUE(m.contains(k)) << k;
    }
    EXPECT_EQ(m.size(), sso["metrics"].size());
    if (std::string(c) != "sat1") {
      EXPECT_FALSE(ReadFile(dir + "/fleet/" + c + "/truth.csv") == sso_truth);
    }
    // From any of these starts the safe mode settles: the panels turn and phi_sp stays bounded afterwards.
    EXPECT_LE(m["stage1_end_orbit"].get<int>(), 6);
    EXPECT_GE(m["panel_turn_orbit"].get<int>(), 7);
    EXPECT_LT(m["phi_sp_deg_steady_mean"].get<double>(), 30.0);
    EXPECT_LE(m["max_abs_dipole_Am2"].get<double>(), 50.0 + 1e-9);
    EXPECT_EQ(m["sunlit_only_violations"], 0);
    EXPECT_LE(fleet["metrics"]["min.phi_sp_deg_steady_mean"].get<double>(), m["phi_sp_deg_steady_mean"].get<double>());
    EXPECT_GE(fleet["metrics"]["max.phi_sp_deg_steady_mean"].get<double>(), m["phi_sp_deg_steady_mean"].get<double>());
    EXPECT_GT(std::filesystem::file_size(dir + "/fleet/" + c + "/plots/fig1_phi_sp.png"), 10000u);
  }
  EXPECT_GT(std::filesystem::file_size(dir + "/fleet/plots/fleet_phi_sp.png"), 20000u);
}

TEST(FleetReference, TheFleetDistributedIsTheFleetInOneProcessAndItsRecordingKnowsEachSpacecraft) {
  const std::string dir = TestDir("fleet_dist");
  const std::string cut = FleetCut(dir, 600);
  const Result d = RunSatsim({"run", cut, "--out", dir + "/dist"}, 73, dir + "/dist.txt");
  ExpectCompleted(d, dir + "/dist");
  const Result p = RunSatsim({"run", cut, "--out", dir + "/inproc", "--inprocess"}, 73, dir + "/inproc.txt");
  ExpectCompleted(p, dir + "/inproc");
  const auto sd = ReadJson(dir + "/dist/summary.json"), sp = ReadJson(dir + "/inproc/summary.json");
  EXPECT_EQ(sd["metrics_by_spacecraft"], sp["metrics_by_spacecraft"]);
  EXPECT_EQ(sd["metrics"], sp["metrics"]);
  std::set<std::string> processes;
  for (auto& [name, n] : sd["nodes"].items()) processes.insert(n["process"].get<std::string>());
  EXPECT_EQ(processes.size(), 12u);   // plant, sensors, actuators, evaluators and eight flight software processes
  for (const char* c : kSpacecraft) {
    SCOPED_TRACE(c);
    const std::string truth = ReadFile(dir + "/dist/" + c + "/truth.csv");
    EXPECT_GT(truth.size(), 100000u);
    EXPECT_TRUE(truth == ReadFile(dir + "/inproc/" + c + "/truth.csv"));
    EXPECT_TRUE(ReadFile(dir + "/dist/" + c + "/safe_mode.csv") == ReadFile(dir + "/inproc/" + c + "/safe_mode.csv"));
    EXPECT_EQ(sd["nodes"][std::string(c) + "_fsw"]["process"], std::string(c) + "_fsw");
  }
  // The recording: each spacecraft's messages counted, and one spacecraft's truth exported alone.
  const Result info = RunSatsim({"info", dir + "/dist/record.db"}, 73, dir + "/info.txt");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("spacecraft sat3"), std::string::npos) << info.output;
  Launcher ex({dir + "/dist/record.db", "--topic", "satsim/plant/truth", "--csv", dir + "/sat3.csv", "--spacecraft",
               "sat3"}, 73, dir + "/export.txt", "satsim-export");
  const Result e = ex.Wait(60);
  ASSERT_EQ(e.exit_code, 0) << e.output;
  const auto rows = Csv(dir + "/sat3.csv");
  ASSERT_EQ(rows.size(), 602u);   // header + steps 0..600
  const auto id_col = std::find(rows[0].begin(), rows[0].end(), "spacecraft_id") - rows[0].begin();
  ASSERT_LT(static_cast<size_t>(id_col), rows[0].size());
  const auto x_col = std::find(rows[0].begin(), rows[0].end(), "p_NB_N[0] [m]") - rows[0].begin();
  const auto truth = Csv(dir + "/dist/sat3/truth.csv");
  ASSERT_EQ(truth.size(), rows.size());
  for (size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][id_col], "3");
    EXPECT_EQ(std::stod(rows[i][x_col]), std::stod(truth[i][2]));
  }
  Launcher bad({dir + "/dist/record.db", "--topic", "satsim/plant/truth", "--csv", dir + "/x.csv", "--spacecraft", "sat9"},
               73, dir + "/bad.txt", "satsim-export");
  const Result b = bad.Wait(60);
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.output.find("sat1, sat2"), std::string::npos) << b.output;
}
