// satsim-ground allowed: the allowed-orbit series of a scenario's orbit, as CSV and figure; errors name
// the problem.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "harness.h"

using namespace satsim::test;

TEST(GroundCli, AllowedOrbitSeriesOfTheMolniyaScenario) {
  const std::string dir = TestDir("ground_allowed");
  Launcher l({"allowed", SourceDir() + "/scenarios/molniya_coast.yaml", "--years", "1", "--out", dir + "/out"}, 56,
             dir + "/allowed.txt", "satsim-ground");
  const Result r = l.Wait(120);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("both"), std::string::npos) << r.output;
  std::ifstream csv(dir + "/out/allowed_orbits.csv");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_GT(rows, 725);   // header + ~731 revolutions of 11.97 h in a year
  EXPECT_LT(rows, 740);
  EXPECT_TRUE(std::filesystem::exists(dir + "/out/plots/fig6_allowed_orbits.png"));
  // A scenario without a plant orbit is refused with the field named.
  const std::string bad = ScenarioVariant("scenarios/molniya_coast.yaml", dir + "/bad.yaml",
                                          [](YAML::Node& root) { root["nodes"][0]["orbit"].remove("inclination_deg"); });
  Launcher b({"allowed", bad, "--out", dir + "/bad"}, 56, dir + "/bad.txt", "satsim-ground");
  const Result rb = b.Wait(60);
  EXPECT_EQ(rb.exit_code, 2);
  EXPECT_NE(rb.output.find("inclination_deg"), std::string::npos) << rb.output;
}

TEST(GroundCli, PlanWritesTimeTaggedTelecommands) {
  const std::string dir = TestDir("ground_plan");
  Launcher l({"plan", SourceDir() + "/scenarios/molniya_coast.yaml", "--from", "0", "--to", "21600000", "--out",
              dir + "/plan.json"},
             56, dir + "/plan.txt", "satsim-ground");
  const Result r = l.Wait(120);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto plan = ReadJson(dir + "/plan.json");
  ASSERT_TRUE(plan.is_object());
  ASSERT_GE(plan["burns"].size(), 1u);
  EXPECT_EQ(plan["telecommands"].size(), 3 * plan["burns"].size());
  EXPECT_EQ(plan["telecommands"][0]["command"], "BURN_ATTITUDE");
  EXPECT_GT(plan["total_dv_mps"].get<double>(), 0.0);
  Launcher bad({"plan", SourceDir() + "/scenarios/molniya_coast.yaml", "--from", "100", "--to", "50", "--out",
                dir + "/bad.json"},
               56, dir + "/bad.txt", "satsim-ground");
  const Result b = bad.Wait(60);
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.output.find("--to must be after --from"), std::string::npos) << b.output;
}
