// Several spacecraft in one scenario (docs/scenario.md, "Several spacecraft"): the `spacecraft:` list, its
// copies (`like:` and `set:`), its refusals, and the isolation of the spacecraft in a run on the in-process bus.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "satsim/nodes/registry.h"
#include "satsim/runtime/host.h"
#include "satsim/runtime/inprocess_bus.h"
#include "satsim/runtime/scenario.h"

using namespace satsim;

namespace {

std::string TestFolder() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string dir = ::testing::TempDir() + "/satsim-fleet-" + info->name() + "-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  return dir;
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = TestFolder() + "/" + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

const char* kHeader = R"(scenario:
  name: f
  epoch_utc: 2026-03-20T12:00:00Z
  duration_s: 20
)";

// Two spacecraft: sat1 with a plant, a magnetometer and a field monitor; sat2 a copy with another orbit and seed.
const char* kFleet = R"(spacecraft:
  - name: sat1
    id: 1
    nodes:
      - name: plant
        kind: plant
        process: plant
        max_step_s: 1
        orbit: {altitude_km: 720, inclination_deg: 98.26}
        attitude: {inertia_diag_kgm2: [1, 2, 3], w_NB_B_degps: [0, 0, 1]}
      - name: mag
        kind: magnetometer
        process: devices
        rate_hz: 1
        noise_sigma_nT: 10
        seed: 7
      - name: fsw
        kind: fsw_monitor
  - name: sat2
    id: 2
    like: sat1
    set:
      plant.orbit.true_anomaly_deg: 90
      mag.seed: 8
)";

runtime::Scenario Load(const std::string& text, const std::string& name = "s") {
  return runtime::LoadScenario(WriteTemp(name, std::string(kHeader) + text));
}

// Loads and fully validates; returns the error text ("" when valid).
std::string ErrorOf(const std::string& text) {
  try {
    nodes::ValidateScenario(Load(text, "e"));
    return "";
  } catch (const runtime::ScenarioError& e) {
    return e.what();
  }
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Runs a scenario in one process on the in-process bus; returns the host's exit code.
int RunInProcess(const runtime::Scenario& s, const std::string& out, runtime::Host** keep = nullptr) {
  std::filesystem::create_directories(out);
  runtime::InProcessBus bus;
  std::set<std::string> all;
  for (const auto& n : s.nodes) all.insert(n.name);
  runtime::Host host(s, nodes::MakeAllNodes(s), all, bus, runtime::HostOptions{"test", out});
  const int rc = host.Run();
  host.WriteStatus(rc);
  return rc;
}

}  // namespace

TEST(Fleet, SpacecraftListExpandsIntoNamedNodesWithTheirIds) {
  const runtime::Scenario s = Load(kFleet);
  ASSERT_TRUE(s.fleet());
  ASSERT_EQ(s.spacecraft.size(), 2u);
  ASSERT_EQ(s.nodes.size(), 6u);
  const char* names[] = {"sat1_plant", "sat1_mag", "sat1_fsw", "sat2_plant", "sat2_mag", "sat2_fsw"};
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(s.nodes[i].name, names[i]);
    EXPECT_EQ(s.nodes[i].spacecraft, i < 3 ? "sat1" : "sat2");
    EXPECT_EQ(s.nodes[i].spacecraft_id, i < 3 ? 1 : 2);
  }
  // Processes as given are shared; a default process is the node's own name.
  EXPECT_EQ(s.nodes[0].process, "plant");
  EXPECT_EQ(s.nodes[3].process, "plant");
  EXPECT_EQ(s.nodes[2].process, "sat1_fsw");
  EXPECT_EQ(s.nodes[5].process, "sat2_fsw");
  EXPECT_EQ(s.ClockNode().name, "sat1_plant");
  EXPECT_EQ(s.nodes[4].path, "spacecraft.sat2.nodes.mag");
  // The copy changed only what `set:` names; the original is untouched.
  EXPECT_EQ(s.nodes[3].config["orbit"]["true_anomaly_deg"].as<double>(), 90.0);
  EXPECT_FALSE(s.nodes[0].config["orbit"]["true_anomaly_deg"]);
  EXPECT_EQ(s.nodes[4].config["seed"].as<int>(), 8);
  EXPECT_EQ(s.nodes[1].config["seed"].as<int>(), 7);
  EXPECT_EQ(ErrorOf(kFleet), "");
  // Only the clock runs at every step by itself; the other plants are declared to run at every step too.
  const auto declared = nodes::DeclareAllNodes(s);
  EXPECT_FALSE(declared[0].every_step);
  EXPECT_TRUE(declared[3].every_step);
}

TEST(Fleet, MalformedFleetsAreRefusedNamingTheField) {
  const std::string fleet = kFleet;
  const struct {
    std::string text, expected;
  } cases[] = {
      {Replace(fleet, "    id: 2\n", "    id: 1\n"), "spacecraft[1].id = 1 is another spacecraft's id"},
      {Replace(fleet, "like: sat1", "like: sat9"), "spacecraft[1].like = 'sat9' is not an earlier spacecraft"},
      {Replace(fleet, "mag.seed: 8", "gyro.seed: 8"), "names node 'gyro', which the copied spacecraft lacks"},
      {Replace(fleet, "plant.orbit.true_anomaly_deg", "plant.orbit_x.true_anomaly_deg"),
       "'orbit_x' is not a mapping of node 'plant'"},
      {Replace(fleet, "mag.seed: 8", "mag.kind: gnss"), "a copy keeps its nodes' names and kinds"},
      {Replace(fleet, "  - name: sat2\n", "  - name: sat2_with_a_long_name\n"), "must be 1..12 characters"},
      {Replace(fleet, "        kind: fsw_monitor\n", "        kind: fsw_monitor\n        process: plant\n"),
       "mixes node kinds of satsim-plant and satsim-fsw"},
      {fleet + "nodes:\n  - name: mon\n    kind: fsw_monitor\n", "is a spacecraft's node"},
      {"  spacecraft_id: 3\n" + fleet, "spacecraft_id is given with a `spacecraft:` list"},
      {Replace(fleet, "        kind: plant\n", "        kind: magnetometer\n"), "exactly one node of kind 'plant'"},
  };
  for (const auto& c : cases) {
    const std::string e = ErrorOf(c.text);
    EXPECT_NE(e.find(c.expected), std::string::npos) << "expected '" << c.expected << "' in: " << e;
  }
  // Each spacecraft's flight software in a process of its own.
  const std::string shared_fsw = Replace(fleet, "        kind: fsw_monitor\n", "        kind: fsw_monitor\n        process: fsw\n");
  const std::string e = ErrorOf(shared_fsw);
  EXPECT_NE(e.find("hosts flight software of spacecraft 'sat1' and 'sat2'"), std::string::npos) << e;
  // A spacecraft whose plant is not its first node.
  const std::string late_plant = std::string(R"(spacecraft:
  - name: sat1
    id: 1
    nodes:
      - name: mag
        kind: magnetometer
      - name: plant
        kind: plant
        orbit: {altitude_km: 720, inclination_deg: 98.26}
        attitude: {inertia_diag_kgm2: [1, 2, 3]}
)");
  EXPECT_NE(ErrorOf(late_plant).find("must be the spacecraft's first node"), std::string::npos) << ErrorOf(late_plant);
}

// Each spacecraft's nodes read only their own spacecraft's samples; a spacecraft gives the truth it gives alone;
// each writes its files in its own folder.
TEST(Fleet, SpacecraftDoNotSeeEachOthersSamplesAndGiveTheirSoloTruth) {
  const std::string dir = TestFolder();
  const runtime::Scenario fleet = Load(kFleet, "fleet");
  ASSERT_EQ(RunInProcess(fleet, dir + "/fleet"), 0);
  // sat2 alone: the same spacecraft as a single-spacecraft scenario with id 2.
  const std::string solo = std::string(R"(  spacecraft_id: 2
nodes:
  - name: plant
    kind: plant
    process: plant
    max_step_s: 1
    orbit: {altitude_km: 720, inclination_deg: 98.26, true_anomaly_deg: 90}
    attitude: {inertia_diag_kgm2: [1, 2, 3], w_NB_B_degps: [0, 0, 1]}
  - name: mag
    kind: magnetometer
    process: devices
    rate_hz: 1
    noise_sigma_nT: 10
    seed: 8
  - name: fsw
    kind: fsw_monitor
)");
  const runtime::Scenario alone = Load(solo, "solo");
  ASSERT_EQ(RunInProcess(alone, dir + "/solo"), 0);
  const std::string truth2 = ReadFile(dir + "/fleet/sat2/truth.csv");
  ASSERT_GT(truth2.size(), 1000u);
  EXPECT_EQ(truth2, ReadFile(dir + "/solo/truth.csv"));
  EXPECT_NE(truth2, ReadFile(dir + "/fleet/sat1/truth.csv"));   // (another orbit: the comparison can fail)
  EXPECT_FALSE(std::filesystem::exists(dir + "/fleet/truth.csv"));
  // Each monitor counted only its own magnetometer's 21 samples (t = 0..20 s), not the other's as well.
  std::ifstream st(dir + "/fleet/status/test.json");
  const nlohmann::json status = nlohmann::json::parse(st);
  for (const char* n : {"sat1_fsw", "sat2_fsw"}) {
    EXPECT_EQ(status["nodes"][n]["metrics"]["fsw_measurements_received"], 21) << n;
  }
  std::ifstream st2(dir + "/solo/status/test.json");
  const nlohmann::json solo_status = nlohmann::json::parse(st2);
  EXPECT_EQ(status["nodes"]["sat2_fsw"]["metrics"], solo_status["nodes"]["fsw"]["metrics"]);
}
