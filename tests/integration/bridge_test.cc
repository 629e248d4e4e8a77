// The hardware-swap contract: the magnetometer from a bridge to (fake) hardware that speaks a framed
// serial protocol, in place of the emulator, with the FSW unchanged, over real processes.
#include <gtest/gtest.h>

#include <cmath>

#include "harness.h"

using namespace satsim::test;

namespace {

std::string BridgeVariant(const std::string& dir, const std::string& hardware) {
  return ScenarioVariant("scenarios/tumble.yaml", dir + "/bridge.yaml", [&](YAML::Node& r) {
    r["scenario"]["duration_s"] = 600;
    YAML::Node m = NodeNamed(r, "magnetometer");
    YAML::Node b;
    b["name"] = "magnetometer";
    b["kind"] = "magnetometer_bridge";
    b["process"] = "devices";
    b["rate_hz"] = 1;
    b["hardware"] = hardware;
    b["hardware_args"].push_back("--noise-nT");
    b["hardware_args"].push_back("50");
    b["hardware_args"].push_back("--seed");
    b["hardware_args"].push_back("7");
    for (size_t i = 0; i < r["nodes"].size(); ++i) {
      if (r["nodes"][i]["name"].as<std::string>() == "magnetometer") r["nodes"][i] = b;
    }
  });
}

}  // namespace

TEST(Bridge, FswRunsUnchangedOnTheBridgedMagnetometer) {
  const std::string dir = TestDir("bridge");
  const std::string emulated = ScenarioVariant("scenarios/tumble.yaml", dir + "/emulated.yaml",
                                               [](YAML::Node& r) { r["scenario"]["duration_s"] = 600; });
  const Result e = RunSatsim({"run", emulated, "--out", dir + "/emulated"}, 34, dir + "/emulated.txt");
  ASSERT_EQ(e.exit_code, 0) << e.output;
  const Result b = RunSatsim({"run", BridgeVariant(dir, "satsim-fake-magnetometer"), "--out", dir + "/bridge"}, 34,
                             dir + "/bridge.txt");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const auto se = ReadJson(dir + "/emulated/summary.json");
  const auto sb = ReadJson(dir + "/bridge/summary.json");
  EXPECT_EQ(sb["metrics"]["bridge_samples"], 601);
  EXPECT_EQ(sb["metrics"]["bridge_crc_errors"], 0);
  EXPECT_EQ(sb["metrics"]["fsw_measurements_received"], 601);
  // The same plant, two magnetometers with the same noise level: the FSW's rate estimate agrees.
  const double we = se["metrics"]["fsw_final_w_perp_degps"], wb = sb["metrics"]["fsw_final_w_perp_degps"];
  EXPECT_GT(we, 0.5);
  EXPECT_NEAR(wb, we, 0.05 * we);
  // Truth is the same run: the plant does not know where its magnetometer sits.
  EXPECT_TRUE(ReadFile(dir + "/emulated/truth.csv") == ReadFile(dir + "/bridge/truth.csv"));
}

TEST(Bridge, MissingHardwareFailsTheRunWithAClearError) {
  const std::string dir = TestDir("bridge_missing");
  const Result b = RunSatsim({"run", BridgeVariant(dir, "/nonexistent/magnetometer-unit"), "--out", dir + "/out"}, 35,
                             dir + "/out.txt");
  EXPECT_NE(b.exit_code, 0);
  const auto s = ReadJson(dir + "/out/summary.json");
  const std::string all = b.output + s.dump();
  EXPECT_NE(all.find("magnetometer hardware"), std::string::npos) << all;
}
