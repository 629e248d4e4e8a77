// Helpers for integration tests: run the launcher, write scenario variants, find processes.
#pragma once

#include <nlohmann/json.hpp>
#include <sys/types.h>
#include <yaml-cpp/yaml.h>

#include <functional>
#include <string>
#include <vector>

namespace satsim::test {

std::string SourceDir();
std::string BinDir();
// A fresh folder for one test's outputs.
std::string TestDir(const std::string& name);

// Writes a copy of a repository scenario with `edit` applied to its YAML tree; returns the path.
std::string ScenarioVariant(const std::string& repo_scenario, const std::string& out_path,
                            const std::function<void(YAML::Node&)>& edit);
YAML::Node NodeNamed(YAML::Node& root, const std::string& name);

struct Result {
  int exit_code = -1;
  double wall_s = 0;
  std::string output;   // stdout + stderr
};

// Starts `satsim ARGS...` with SATSIM_DOMAIN_ID = domain; Wait() collects it. Each test has domains of its
// own (30..78); the scenarios' defaults (42, 50, 51, 55, 57, 58) and the benchmarks' (47, 49) are refused.
class Launcher {
 public:
  // Runs BinDir()/exe (the launcher `satsim` unless told otherwise).
  Launcher(const std::vector<std::string>& args, int domain, const std::string& log_path,
           const std::string& exe = "satsim");
  ~Launcher();
  pid_t pid() const { return pid_; }
  Result Wait(double timeout_s = 600);
  bool running();

 private:
  pid_t pid_ = -1;
  std::string log_path_;
  double start_ = 0;
  bool waited_ = false;
  Result result_;
};

// A shell command in the background (its output to `log`); Wait() gives its exit code, -1 on timeout.
class Background {
 public:
  Background(const std::string& cmd, const std::string& log);
  int Wait(double timeout_s);

 private:
  std::string rc_path_;
};

// The run in `dir` completed: exit 0, summary.json says so, every node completed (gtest assertions).
void ExpectCompleted(const Result& r, const std::string& dir);

// Two runs of a fleet give every spacecraft of `spacecraft` the same truth.csv (non-trivial, byte for byte) and
// the same metrics under metrics_by_spacecraft, and the same fleet-wide metrics (gtest assertions; `what`
// names the second run in the messages).
void ExpectSameFleet(const std::string& dir_a, const std::string& dir_b, const std::vector<std::string>& spacecraft,
                     const std::string& what);

// A closed-loop cut for transport comparisons: scenarios/safe_mode_sso.yaml's first `duration_s` (the FSW's
// magnetorquer commands act on the plant, so a lost, duplicated or foreign sample changes the truth, as it
// cannot in the open-loop tumble), without plots; `modify` may change it further (another attitude, seed).
std::string ClosedLoopCut(const std::string& out_path, double duration_s,
                          const std::function<void(YAML::Node&)>& modify = {});

Result RunSatsim(const std::vector<std::string>& args, int domain, const std::string& log_path);

// Processes whose command line contains `needle` (e.g. a run's output folder).
std::vector<pid_t> ProcessesWith(const std::string& needle);
std::string CommandLine(pid_t pid);
// Waits until the run in `dir` reports at least `step` steps (progress file); false on timeout.
bool WaitForStep(const std::string& dir, uint64_t step, double timeout_s);
nlohmann::json ReadJson(const std::string& path);
std::string ReadFile(const std::string& path);
double Now();

}  // namespace satsim::test
