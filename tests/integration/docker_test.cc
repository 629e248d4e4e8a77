// Runs in containers (satsim run --docker, docs/docker.md): the same truth as the native run, bit for
// bit; a stopped FSW container is named, the run ends, and no container or network is left.
// The images are built once by the CTest fixture `docker_images` (docker/build-images.sh).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <thread>

#include "harness.h"

using namespace satsim::test;

namespace {

std::string Shell(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  return out;
}

// `run_id`: the run's id (summary.json); its containers, network and label are satsim-<run id>.
void ExpectNoContainerLeft(const std::string& run_id) {
  ASSERT_FALSE(run_id.empty());
  const std::string run = "satsim-" + run_id;
  EXPECT_EQ(Shell("docker ps -aq --filter label=satsim.run=" + run), "") << "containers left behind";
  EXPECT_EQ(Shell("docker network ls -q --filter name=^" + run + "$"), "") << "network left behind";
}

// Runs `scenario` natively and in containers; the plant's truth.csv must be byte-identical.
void ExpectSameTruth(const std::string& scenario, const std::string& dir, int domain) {
  const Result native = RunSatsim({"run", scenario, "--out", dir + "/native", "--no-plots"}, domain, dir + "/native.txt");
  ASSERT_EQ(native.exit_code, 0) << native.output;
  Launcher l({"run", scenario, "--docker", "--out", dir + "/docker", "--no-plots"}, domain, dir + "/docker.txt");
  const Result docker = l.Wait(900);
  ASSERT_EQ(docker.exit_code, 0) << docker.output;
  const auto s = ReadJson(dir + "/docker/summary.json");
  EXPECT_EQ(s["mode"], "docker");
  EXPECT_EQ(s["recording"]["complete"], true);
  EXPECT_EQ(s["recording"]["readers"], "taps");   // the containers' processes tap their writes for the recorder
  EXPECT_EQ(s["recording"]["lost_samples"], 0);
  const std::string a = ReadFile(dir + "/native/truth.csv"), b = ReadFile(dir + "/docker/truth.csv");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "truth differs between the native and the docker run";
  EXPECT_EQ(ReadJson(dir + "/native/summary.json")["metrics"], s["metrics"]);
  ExpectNoContainerLeft(s["run_id"].get<std::string>());
}

}  // namespace

TEST(Docker, TumbleInContainersGivesTheNativeTruthBitForBit) {
  const std::string dir = TestDir("docker_tumble");
  ExpectSameTruth(SourceDir() + "/scenarios/tumble.yaml", dir, 52);
}

// Paper 000's scenario, 7 processes, cut to two orbits (the whole 15 orbits: docs/docker.md).
TEST(Docker, SafeModeInContainersGivesTheNativeTruthBitForBit) {
  const std::string dir = TestDir("docker_safe_mode");
  const std::string scenario = ScenarioVariant("scenarios/safe_mode_sso.yaml", dir + "/safe_mode_2orbits.yaml",
                                               [](YAML::Node& r) {
                                                 r["scenario"]["duration_s"] = 12000;
                                                 r["scenario"].remove("plots");   // relative to the repository
                                               });
  ExpectSameTruth(scenario, dir, 53);
}

TEST(Docker, StoppedFswContainerIsNamedAndNothingIsLeft) {
  const std::string dir = TestDir("docker_stop");
  const std::string out = dir + "/run";
  const std::string scenario = ScenarioVariant("scenarios/tumble.yaml", dir + "/long.yaml", [](YAML::Node& r) {
    r["scenario"]["duration_s"] = 86400 * 10;
    r["runtime"]["node_timeout_s"] = 5;
  });
  const std::string run_id = "dockerstop" + std::to_string(getpid());
  Launcher l({"run", scenario, "--docker", "--out", out, "--run-id", run_id}, 54, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(out, 300, 600)) << ReadFile(dir + "/run.txt");
  const std::string fsw = "satsim-" + run_id + "-fsw";
  const double t_stop = Now();
  Shell("docker stop -t 2 " + fsw);
  const Result r = l.Wait(120);
  EXPECT_LT(Now() - t_stop, 30.0) << "the run did not end";
  EXPECT_NE(r.exit_code, 0) << r.output;
  const auto s = ReadJson(out + "/summary.json");
  ASSERT_TRUE(s.is_object()) << r.output;
  EXPECT_EQ(s["result"], "failed");
  const std::string error = s["error"];
  EXPECT_NE(error.find("'fsw'"), std::string::npos) << error;
  ExpectNoContainerLeft(run_id);
}
