// Runs in containers (satsim run --docker, docs/docker.md): the same truth as the native run, bit for
// bit (a fleet's too, each spacecraft's); a stopped FSW container is named, the run ends, and no container or network is left, even when
// the launcher itself is killed. The README's plain docker-compose command ends with the run's verdict.
// The images are built once by the CTest fixture `docker_images` (docker/build-images.sh).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include <cstdio>
#include <filesystem>
#include <thread>

#include "harness.h"

using namespace satsim::test;
namespace fs = std::filesystem;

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

// The README's docker-compose command, with SATSIM_OUT set to `out` (the README's own line, so that the
// test fails when the documented command does).
std::string ReadmeComposeCommand(const std::string& out) {
  std::ifstream f(SourceDir() + "/README.md");
  std::string line;
  const std::string prefix = "SATSIM_OUT=$PWD/out/compose ";
  while (std::getline(f, line)) {
    if (line.find("docker-compose -f docker/compose.yaml up") == std::string::npos) continue;
    if (line.rfind(prefix, 0) != 0) return "";
    return "SATSIM_OUT=" + out + " " + line.substr(prefix.size());
  }
  return "";
}

// `cmd` by bash in the source folder, output into `log`, in a compose project of its own; not waited for.
pid_t StartCompose(const std::string& project, const std::string& cmd, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("COMPOSE_PROJECT_NAME", project.c_str(), 1);
    if (chdir(SourceDir().c_str()) != 0) _exit(127);
    const std::string line = cmd + " > '" + log + "' 2>&1";
    execl("/bin/bash", "bash", "-c", line.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

int WaitExit(pid_t pid, double timeout_s) {
  const double deadline = Now() + timeout_s;
  int status = 0;
  while (Now() < deadline) {
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

void ComposeDown(const std::string& project) {
  Shell("cd " + SourceDir() + " && COMPOSE_PROJECT_NAME=" + project +
        " docker-compose -f docker/compose.yaml down -t 2 > /dev/null 2>&1");
  EXPECT_EQ(Shell("docker ps -aq --filter label=com.docker.compose.project=" + project), "") << "containers left";
}

}  // namespace

// docs/docker.md, README: the plain docker-compose command ends with the verdict of `satsim verdict` (exit 0
// only when complete) and gives the native run's truth, metrics and a complete recording.
TEST(Docker, ReadmeComposeCommandEndsWithTheRunsVerdictAndTheNativeTruth) {
  const std::string dir = TestDir("compose");
  const Result native = RunSatsim({"run", SourceDir() + "/scenarios/tumble.yaml", "--out", dir + "/native", "--no-plots"},
                                  82, dir + "/native.txt");
  ASSERT_EQ(native.exit_code, 0) << native.output;
  const std::string cmd = ReadmeComposeCommand(dir + "/compose");
  ASSERT_FALSE(cmd.empty()) << "no docker-compose command of the documented form in README.md";
  const std::string project = "satsimtest" + std::to_string(getpid());
  const int rc = WaitExit(StartCompose(project, cmd, dir + "/compose.txt"), 600);
  ComposeDown(project);
  ASSERT_EQ(rc, 0) << ReadFile(dir + "/compose.txt");
  const auto s = ReadJson(dir + "/compose/summary.json");
  ASSERT_TRUE(s.is_object()) << ReadFile(dir + "/compose.txt");
  EXPECT_EQ(s["result"], "completed") << s.dump(2);
  EXPECT_EQ(s["mode"], "compose");
  EXPECT_EQ(s["recording"]["complete"], true);
  EXPECT_EQ(s["recording"]["lost_samples"], 0);
  const auto n = ReadJson(dir + "/native/summary.json");
  EXPECT_EQ(s["steps"], n["steps"]);
  EXPECT_EQ(s["metrics"], n["metrics"]);
  const std::string a = ReadFile(dir + "/native/truth.csv"), b = ReadFile(dir + "/compose/truth.csv");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "truth differs between the native and the compose run";
}

// A container killed in the middle: compose stops the others and the verdict; the command fails, and
// summary.json says which process gave no status.
TEST(Docker, ComposeRunWithAKilledContainerFailsAndSaysWhich) {
  const std::string dir = TestDir("compose_kill");
  fs::create_directories(dir + "/scenarios");
  ScenarioVariant("scenarios/tumble.yaml", dir + "/scenarios/long.yaml", [](YAML::Node& r) {
    r["scenario"]["duration_s"] = 86400 * 10;
  });
  const std::string cmd = ReadmeComposeCommand(dir + "/compose");
  ASSERT_FALSE(cmd.empty());
  const std::string project = "satsimtestkill" + std::to_string(getpid());
  const pid_t up = StartCompose(project, "SATSIM_SCENARIO_DIR=" + dir + "/scenarios SATSIM_SCENARIO=/scenarios/long.yaml " + cmd,
                                dir + "/compose.txt");
  const bool started = WaitForStep(dir + "/compose", 300, 600);
  Shell("docker kill " + project + "_fsw_1 > /dev/null 2>&1");
  const int rc = WaitExit(up, 120);
  ComposeDown(project);
  ASSERT_TRUE(started) << ReadFile(dir + "/compose.txt");
  EXPECT_NE(rc, 0) << ReadFile(dir + "/compose.txt");
  const auto s = ReadJson(dir + "/compose/summary.json");
  ASSERT_TRUE(s.is_object()) << ReadFile(dir + "/compose.txt");
  EXPECT_EQ(s["result"], "failed");
  const std::string error = s["error"];
  EXPECT_NE(error.find("fsw"), std::string::npos) << error;
}

// A launcher killed with SIGKILL cannot clean up: its reaper removes the run's containers and network.
TEST(Docker, KilledLauncherLeavesNoContainerNorNetwork) {
  const std::string dir = TestDir("docker_kill_launcher");
  const std::string out = dir + "/run";
  const std::string scenario = ScenarioVariant("scenarios/tumble.yaml", dir + "/long.yaml", [](YAML::Node& r) {
    r["scenario"]["duration_s"] = 86400 * 10;
  });
  const std::string run_id = "dockerkill" + std::to_string(getpid());
  Launcher l({"run", scenario, "--docker", "--out", out, "--run-id", run_id}, 56, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(out, 300, 600)) << ReadFile(dir + "/run.txt");
  ASSERT_NE(Shell("docker ps -q --filter label=satsim.run=satsim-" + run_id), "");
  kill(l.pid(), SIGKILL);
  l.Wait(10);
  const double deadline = Now() + 60;
  while (Now() < deadline && !ProcessesWith("--dir " + out).empty()) {   // the reaper at work
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  EXPECT_TRUE(ProcessesWith("--dir " + out).empty()) << "the reaper did not finish";
  ExpectNoContainerLeft(run_id);
  EXPECT_NE(ReadFile(out + "/logs/reaper.log").find("containers and network removed"), std::string::npos);
}

// (tumble in containers was compared here too; tumble is open loop, so its truth could not show what the
// containers' transport did: the closed-loop safe mode below is the comparison.)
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

// A fleet in containers (issue 21: "the docker mode handles several spacecraft"): safe_mode_fleet's 12
// processes, a container each, for two minutes: every spacecraft's truth equals the native run's, byte for
// byte, and so do the fleet's and each spacecraft's metrics; nothing is left behind.
TEST(Docker, AFleetInContainersGivesEverySpacecraftsNativeTruth) {
  const std::string dir = TestDir("docker_fleet");
  const std::string scenario = ScenarioVariant("scenarios/safe_mode_fleet.yaml", dir + "/fleet_cut.yaml", [](YAML::Node& r) {
    r["scenario"]["duration_s"] = 120;
    r["scenario"].remove("plots");
    r["scenario"].remove("fleet_plots");
  });
  const Result native = RunSatsim({"run", scenario, "--out", dir + "/native", "--no-plots"}, 86, dir + "/native.txt");
  ASSERT_EQ(native.exit_code, 0) << native.output;
  Launcher l({"run", scenario, "--docker", "--out", dir + "/docker", "--no-plots"}, 86, dir + "/docker.txt");
  const Result docker = l.Wait(900);
  ASSERT_EQ(docker.exit_code, 0) << docker.output;
  const auto s = ReadJson(dir + "/docker/summary.json");
  EXPECT_EQ(s["mode"], "docker");
  EXPECT_EQ(s["recording"]["complete"], true);
  EXPECT_EQ(s["recording"]["lost_samples"], 0);
  ExpectSameFleet(dir + "/native", dir + "/docker", {"sat1", "sat2", "sat3", "sat4", "sat5", "sat6", "sat7", "sat8"},
                  "in containers");
  ExpectNoContainerLeft(s["run_id"].get<std::string>());
}

// A secured run in containers (docs/security.md "Docker mode"): the containers share one network and IPC
// namespace and discover peer to peer, each with its own identity only. The security folder lies in the
// scenario's folder (mounted into every container): looked at from inside the running FSW container, it holds
// the FSW's identity and nothing else (no CA, no other key), read-only. Tumble (9 h of it, to be looked at while
// it runs) gives the native unsecured truth byte for byte, and the summary names who took part.
TEST(Docker, ASecuredRunInContainersGivesTheNativeTruthAndEachContainerOnlyItsIdentity) {
  const std::string dir = TestDir("docker_secured");
  const std::string tumble = ScenarioVariant("scenarios/tumble.yaml", dir + "/tumble_long.yaml", [](YAML::Node& r) {
    r["scenario"]["duration_s"] = 32400;
  });
  const std::string sec = dir + "/sec";
  const Result init = RunSatsim({"security", "init", sec, "--scenario", tumble}, 87, dir + "/init.txt");
  ASSERT_EQ(init.exit_code, 0) << init.output;
  const Result native = RunSatsim({"run", tumble, "--out", dir + "/native", "--no-plots"}, 87, dir + "/native.txt");
  ASSERT_EQ(native.exit_code, 0) << native.output;
  Launcher l({"run", tumble, "--docker", "--security", sec, "--out", dir + "/docker", "--no-plots"}, 87,
             dir + "/docker.txt");
  std::string fsw;
  for (int i = 0; i < 600 && fsw.empty(); ++i) {
    fsw = Shell("docker ps --filter volume=" + sec + "/fsw --format '{{.Names}}' | head -1");   // (this run's only)
    if (!fsw.empty()) fsw.pop_back();   // (the newline)
    else std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_FALSE(fsw.empty()) << "no fsw container seen";
  const std::string inside = Shell("docker exec " + fsw + " sh -c 'ls " + sec + "; echo --; ls " + sec +
                                   "/fsw; echo --; test -r " + sec + "/plant/key.pem && echo plant-key-readable; touch " +
                                   sec + "/fsw/x 2>&1 || echo read-only'");
  EXPECT_EQ(inside.substr(0, inside.find("--")), "fsw\n") << inside;
  EXPECT_NE(inside.find("key.pem"), std::string::npos) << inside;
  EXPECT_EQ(inside.find("plant-key-readable"), std::string::npos) << inside;
  EXPECT_NE(inside.find("read-only"), std::string::npos) << inside;
  const Result docker = l.Wait(900);
  ASSERT_EQ(docker.exit_code, 0) << docker.output;
  const auto s = ReadJson(dir + "/docker/summary.json");
  EXPECT_EQ(s["mode"], "docker");
  EXPECT_EQ(s["security"]["secured"], true);
  EXPECT_EQ(s["security"]["identities"]["fsw"], "CN=fsw,O=satsim");
  EXPECT_EQ(s["recording"]["complete"], true);
  EXPECT_TRUE(ReadFile(dir + "/native/truth.csv") == ReadFile(dir + "/docker/truth.csv")) << "truth differs";
  ExpectNoContainerLeft(s["run_id"].get<std::string>());
}
