// Reference test of paper 000: scenarios/safe_mode_sso.yaml over real processes (every node its own
// process), checked against the paper's results, and the same run in one process giving the same truth.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "harness.h"

using namespace satsim::test;

TEST(SafeModeReference, PapersResultsOverDdsAndInProcessAlike) {
  const std::string dir = TestDir("safe_mode_sso");
  const std::string scenario = SourceDir() + "/scenarios/safe_mode_sso.yaml";
  // --no-record: this test is about the paper; tests/integration/recorder_test.cc covers recording.
  const Result r = RunSatsim({"run", scenario, "--out", dir + "/dist", "--no-record"}, 36, dir + "/dist.txt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = ReadJson(dir + "/dist/summary.json");
  const auto& m = s["metrics"];
  // Paper: from phi_sp = pi the transient is over by the start of orbit 4.
  EXPECT_GE(m["stage1_end_orbit"].get<int>(), 2);
  EXPECT_LE(m["stage1_end_orbit"].get<int>(), 4);
  // Paper: the panels turn at the start of orbit 7.
  EXPECT_EQ(m["panel_turn_orbit"], 7);
  // Afterwards (orbits 8..15) phi_sp small and steady. The paper prints only figures here, no number:
  // these are REGRESSION bounds from this implementation's own run (docs/safe_mode.md: means 14-19 deg),
  // not the paper's: orbit means below 25 deg, never above 40 deg, orbit means within 8 deg of each other.
  const auto means = m["phi_sp_deg_orbit_mean"].get<std::vector<double>>();
  const auto maxes = m["phi_sp_deg_orbit_max"].get<std::vector<double>>();
  ASSERT_EQ(means.size(), 15u);
  double lo = 1e9, hi = -1e9;
  for (size_t i = 7; i < 15; ++i) {
    EXPECT_LT(means[i], 25.0) << "orbit " << i + 1;
    EXPECT_LT(maxes[i], 40.0) << "orbit " << i + 1;
    lo = std::min(lo, means[i]);
    hi = std::max(hi, means[i]);
  }
  EXPECT_LT(hi - lo, 8.0);
  // The dipole limit is never exceeded; the magnetorquers are never on outside full sunlight after damping.
  EXPECT_LE(m["max_abs_dipole_Am2"].get<double>(), 50.0 + 1e-9);
  EXPECT_EQ(m["sunlit_only_violations"], 0);
  EXPECT_GT(m["mtb_dipole_impulse_Am2s"].get<double>(), 0.0);
  EXPECT_NEAR(m["gamma_deg"].get<double>(), m["fsw_gamma_cmd_deg"].get<double>(), 0.1);   // the drive got there
  for (const char* fig : {"fig1_phi_sp", "fig2_alpha", "fig3_orbits5_15", "fig4_torques", "fig5_dipole_orbits6_7"}) {
    EXPECT_GT(std::filesystem::file_size(dir + "/dist/plots/" + std::string(fig) + ".png"), 10000u) << fig;
  }
  for (const char* node : {"plant", "gnss", "magnetometer", "fsw", "mtb", "sad", "evaluator"}) {
    EXPECT_EQ(s["nodes"][node]["exit_status"], "exit 0") << node;
  }

  const Result in = RunSatsim({"run", scenario, "--out", dir + "/inproc", "--inprocess", "--no-plots"}, 36,
                              dir + "/inproc.txt");
  ASSERT_EQ(in.exit_code, 0) << in.output;
  EXPECT_TRUE(ReadFile(dir + "/dist/truth.csv") == ReadFile(dir + "/inproc/truth.csv"));
  EXPECT_EQ(ReadJson(dir + "/inproc/summary.json")["metrics"], m);
}

// A run shorter than the paper's (a 2-orbit cut): its figures are made from what it has, and the two that show later
// orbits (3: orbits 4-15, 5: orbits 5-7) are left out with a line saying why, instead of gnuplot stopping the whole
// script at the first empty figure.
TEST(SafeModeReference, ACutOfTheScenarioGetsTheFiguresItHasDataFor) {
  const std::string dir = TestDir("safe_mode_cut_plots");
  const std::string scenario = ClosedLoopCut(dir + "/cut.yaml", 11880, nullptr);
  const Result r = RunSatsim({"run", scenario, "--out", dir + "/run", "--inprocess"}, 36, dir + "/run.txt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::filesystem::create_directories(dir + "/run/plots");
  const std::string log = dir + "/gnuplot.txt";
  const int rc = std::system(("gnuplot -e \"dir='" + dir + "/run'\" " + SourceDir() + "/scenarios/plots/safe_mode.gp > " +
                              log + " 2>&1").c_str());
  EXPECT_EQ(rc, 0) << ReadFile(log);
  for (const char* fig : {"fig1_phi_sp", "fig2_alpha", "fig4_torques"}) {
    const std::string png = dir + "/run/plots/" + std::string(fig) + ".png";
    EXPECT_TRUE(std::filesystem::exists(png) && std::filesystem::file_size(png) > 10000u) << fig << ReadFile(log);
  }
  for (const char* fig : {"fig3_orbits5_15", "fig5_dipole_orbits6_7"}) {
    EXPECT_FALSE(std::filesystem::exists(dir + "/run/plots/" + std::string(fig) + ".png")) << fig;
    EXPECT_NE(ReadFile(log).find(std::string(fig) + ".png not made: the run ends at orbit 2.00"), std::string::npos)
        << ReadFile(log);
  }
}
