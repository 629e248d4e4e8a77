// Four Molniya spacecraft and one ground antenna (scenarios/molniya_constellation.yaml, docs/ground.md "The
// ground station as a place"): a year in one process, every spacecraft kept in its bounds from its own
// downlinked telemetry, the antenna never serving two at once (the contact evaluator, from truth), each
// spacecraft's FSW seeing only its own telecommands; and a cut of the year distributed (one process per FSW)
// giving the one-process truth bit for bit, and its recording replayed into the evaluators giving its metrics.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "harness.h"

using namespace satsim::test;

namespace {
const char* kSpacecraft[] = {"m1", "m2", "m3", "m4"};

size_t Lines(const std::string& path) {
  std::ifstream f(path);
  size_t n = 0;
  for (std::string line; std::getline(f, line);) ++n;
  return n;
}
}  // namespace

TEST(Constellation, OneAntennaKeepsFourMolniyaPlanesInTheirBoundsForAYear) {
  const std::string dir = TestDir("constellation_year");
  const Result r = RunSatsim({"run", SourceDir() + "/scenarios/molniya_constellation.yaml", "--out", dir + "/run",
                              "--inprocess", "--no-record"}, 74, dir + "/run.txt");
  ExpectCompleted(r, dir + "/run");
  const auto s = ReadJson(dir + "/run/summary.json");
  const auto& m = s["metrics"];
  // The one antenna, checked from truth by the contact evaluator.
  EXPECT_EQ(m["antenna_conflicts"], 0);
  EXPECT_EQ(m["uplinks_out_of_view"], 0);
  EXPECT_EQ(m["contact_geometry_errors"], 0);
  EXPECT_EQ(m["contact_truth_missing"], 0);
  EXPECT_EQ(m["contacts_checked"], m["contacts"]);
  EXPECT_EQ(m["ground_contacts_lost"], 0);
  EXPECT_EQ(m["ground_telecommands_expired"], 0);
  EXPECT_EQ(m["ground_nacks"], 0);
  EXPECT_GT(m["uplinks_checked"].get<int>(), 0);
  EXPECT_EQ(m["uplinks_checked"], m["ground_telecommands_sent"]);
  for (const char* c : kSpacecraft) {
    SCOPED_TRACE(c);
    const auto& x = s["metrics_by_spacecraft"][c];
    // Each kept in its h_pi band and RAAN-drift bound all year, with no Sun limit broken in a burn.
    EXPECT_EQ(x["bound_violations"], 0);
    EXPECT_EQ(x["sun_constraint_violations"], 0);
    EXPECT_GE(x["burns"].get<int>(), 2);
    EXPECT_GT(x["uncontrolled_bound_violations"].get<int>(), 0);
    // Served about once a day (one northern apogee a day over the site), planned from its own telemetry.
    EXPECT_GT(x["contacts"].get<int>(), 300);
    EXPECT_GT(x["telemetry_heard"].get<int>(), 300);
    // Its FSW saw exactly its own telecommands: all sent to it, accepted and executed, no other's.
    EXPECT_EQ(x["fsw_tc_accepted"], x["telecommands_sent"]);
    EXPECT_EQ(x["fsw_tc_rejected"], 0);
    EXPECT_EQ(x["fsw_tc_executed"], x["telecommands_sent"]);
    EXPECT_EQ(x["fsw_tc_execution_failures"], 0);
    const double f = x["allowed_orbit_fraction"];
    EXPECT_GT(f, 0.3);   // paper 002: 30-70 % of the orbits allow a correction
    EXPECT_LT(f, 0.8);
  }
  // The planes see the Sun differently: their allowed fractions differ.
  EXPECT_NE(s["metrics_by_spacecraft"]["m1"]["allowed_orbit_fraction"], s["metrics_by_spacecraft"]["m2"]["allowed_orbit_fraction"]);
  EXPECT_GT(Lines(dir + "/run/visibility.csv"), 4u * 300);
  EXPECT_EQ(Lines(dir + "/run/contacts.csv"), 1 + m["contacts"].get<size_t>() + m["ground_contacts_missed"].get<size_t>());
  EXPECT_EQ(Lines(dir + "/run/uplinks.csv"), 1 + m["ground_telecommands_sent"].get<size_t>() + m["ground_telecommands_relayed"].get<size_t>() +
                                                     m["ground_telecommands_expired"].get<size_t>());
  EXPECT_TRUE(std::filesystem::exists(dir + "/run/plots/constellation_hp.png"));
}

TEST(Constellation, DistributedEqualsOneProcessBitForBit) {
  const std::string dir = TestDir("constellation_cut");
  const std::string cut = ScenarioVariant("scenarios/molniya_constellation.yaml", dir + "/cut.yaml", [](YAML::Node& root) {
    root["scenario"]["duration_s"] = 30 * 86400;
    root["scenario"].remove("fleet_plots");
  });
  const Result d = RunSatsim({"run", cut, "--out", dir + "/dds"}, 74, dir + "/dds.txt");
  ExpectCompleted(d, dir + "/dds");
  const Result i = RunSatsim({"run", cut, "--out", dir + "/in", "--inprocess", "--no-record"}, 74, dir + "/in.txt");
  ExpectCompleted(i, dir + "/in");
  for (const char* c : kSpacecraft) {
    SCOPED_TRACE(c);
    const std::string truth = ReadFile(dir + "/dds/" + c + "/truth.csv");
    ASSERT_GT(truth.size(), 10000u);
    EXPECT_TRUE(truth == ReadFile(dir + "/in/" + c + "/truth.csv"));
  }
  EXPECT_TRUE(ReadFile(dir + "/dds/contacts.csv") == ReadFile(dir + "/in/contacts.csv"));
  EXPECT_TRUE(ReadFile(dir + "/dds/uplinks.csv") == ReadFile(dir + "/in/uplinks.csv"));
  const auto m = ReadJson(dir + "/dds/summary.json")["metrics"];
  EXPECT_GT(m["contacts"].get<int>(), 4 * 20);
  EXPECT_EQ(m["antenna_conflicts"], 0);
  // The figures again from the recording (`satsim plot`): the evaluators of the four and the contact evaluator,
  // fed by a replay of the others, give every metric of the run.
  const Result plot = RunSatsim({"plot", dir + "/dds"}, 74, dir + "/plot.txt");
  ASSERT_EQ(plot.exit_code, 0) << plot.output;
  EXPECT_NE(plot.output.find("equal to the run's summary.json"), std::string::npos) << plot.output;
  EXPECT_EQ(plot.output.find("(the run's summary.json:"), std::string::npos) << plot.output;
}
