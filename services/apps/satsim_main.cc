// satsim: the launcher.
//   satsim run SCENARIO.yaml --out DIR [--inprocess]   run a scenario; DIR gets logs/, status/, summary.json
//   satsim validate SCENARIO.yaml                      check a scenario without running it
// Distributed runs start one process per scenario `process`, supervise them, and stop them all on
// completion, failure, Ctrl-C or SIGTERM (children also die with the launcher: PR_SET_PDEATHSIG).
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "recording.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/dds_bus.h"
#include "satsim/runtime/files.h"
#include "satsim/runtime/host.h"
#include "satsim/runtime/inprocess_bus.h"
#include "satsim/runtime/log.h"

using namespace satsim;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::atomic<int> g_signal{0};
void OnSignal(int sig) { g_signal = sig; }

struct Child {
  std::string process;
  std::string executable;
  std::vector<std::string> nodes;
  pid_t pid = -1;
  bool exited = false;
  int exit_code = -1;     // exit status, or 128 + signal
  std::string how;        // "exit 0", "signal 9 (Killed)"
};

std::string BinDir() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : self.parent_path().string();
}

// A child's output: through a pipe into its log file, by a thread of the launcher that also keeps the
// first error line (the cause; what follows is mostly its consequences). The log may live on the disk that filled up, and the status file that would have said
// why may be missing: the verdict then still has the process's own words (docs/reliability.md).
class ChildOutput {
 public:
  ChildOutput(int read_fd, const std::string& log_path) : fd_(read_fd) {
    log_ = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  }
  ~ChildOutput() {
    close(fd_);
    if (log_ >= 0) close(log_);
  }
  void Pump() {
    char buf[4096];
    std::string line;
    while (true) {
      const ssize_t n = read(fd_, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      if (log_ >= 0 && write(log_, buf, static_cast<size_t>(n)) != n) {
        // (A full disk: the log is cut here; the error lines are still kept below.)
      }
      for (ssize_t i = 0; i < n; ++i) {
        if (buf[i] != '\n') {
          if (line.size() < 2000) line += buf[i];
          continue;
        }
        const auto at = line.find("[error] ");
        if (at != std::string::npos) {
          std::lock_guard<std::mutex> lock(mutex_);
          if (first_error_.empty()) first_error_ = line.substr(at + 8);
        }
        line.clear();
      }
    }
  }
  std::string first_error() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return first_error_;
  }

 private:
  int fd_;
  int log_ = -1;
  mutable std::mutex mutex_;
  std::string first_error_;
};

std::mutex g_outputs_mutex;
std::map<pid_t, std::shared_ptr<ChildOutput>> g_outputs;

// The first error line a child printed ("" if none).
std::string FirstError(pid_t pid) {
  std::lock_guard<std::mutex> lock(g_outputs_mutex);
  auto it = g_outputs.find(pid);
  return it == g_outputs.end() ? "" : it->second->first_error();
}

pid_t Spawn(const std::string& exe, const std::vector<std::string>& args, const std::string& log_path) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe failed: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    setpgid(0, 0);   // its own process group: the launcher stops it with everything it started
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    std::fprintf(stderr, "cannot execute %s\n", exe.c_str());
    _exit(127);
  }
  setpgid(pid, pid);   // (also here: the child may not have run yet when the launcher signals its group)
  close(fds[1]);
  auto out = std::make_shared<ChildOutput>(fds[0], log_path);
  {
    std::lock_guard<std::mutex> lock(g_outputs_mutex);
    g_outputs[pid] = out;
  }
  std::thread([out] { out->Pump(); }).detach();
  return pid;
}

std::string Describe(int status, int* code) {
  if (WIFEXITED(status)) {
    *code = WEXITSTATUS(status);
    return "exit " + std::to_string(*code);
  }
  if (WIFSIGNALED(status)) {
    *code = 128 + WTERMSIG(status);
    return "signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  }
  *code = -1;
  return "unknown";
}

bool ReadProgress(const std::string& dir, int64_t& t_ns, int64_t& total_ns, uint64_t& step) {
  std::ifstream f(dir + "/progress");
  return static_cast<bool>(f >> t_ns >> total_ns >> step);
}

void ShowProgress(const std::string& dir, Clock::time_point start, bool final_line) {
  int64_t t = 0, total = 1;
  uint64_t step = 0;
  if (!ReadProgress(dir, t, total, step)) return;
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  const bool tty = isatty(STDERR_FILENO);
  std::fprintf(stderr, "%s[satsim] t = %.1f / %.1f s (%5.1f %%), step %llu, %.0fx real time%s", tty ? "\r" : "",
               t * 1e-9, total * 1e-9, 100.0 * t / std::max<int64_t>(total, 1), static_cast<unsigned long long>(step),
               wall > 0 ? t * 1e-9 / wall : 0.0, (tty && !final_line) ? "" : "\n");
  std::fflush(stderr);
}

void StopAll(std::vector<Child>& children) {
  for (auto& c : children) {
    if (!c.exited && c.pid > 0) {
      kill(-c.pid, SIGCONT);   // a stopped (hung) process handles SIGTERM only once continued
      kill(-c.pid, SIGTERM);   // (its process group: what it started goes too)
    }
  }
  const auto deadline = Clock::now() + std::chrono::milliseconds(1500);
  for (auto& c : children) {
    while (!c.exited && Clock::now() < deadline) {
      int status = 0;
      if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
        c.exited = true;
        c.how = Describe(status, &c.exit_code) + " (stopped by the launcher)";
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
  }
  for (auto& c : children) {
    if (!c.exited) {
      kill(-c.pid, SIGKILL);
      int status = 0;
      waitpid(c.pid, &status, 0);
      c.exited = true;
      c.how = Describe(status, &c.exit_code) + " (killed by the launcher)";
    }
  }
}

nlohmann::json ReadStatus(const std::string& dir, const std::string& process) {
  std::ifstream f(dir + "/status/" + process + ".json");
  if (!f) return nullptr;
  try {
    return nlohmann::json::parse(f);
  } catch (const std::exception&) {
    return nullptr;
  }
}

struct Outcome {
  bool ok = false;
  std::string error;
  uint64_t steps = 0;
  double wall_s = 0;
  double loop_wall_s = 0;   // the clock's step loop only (start-up and shut-down excluded)
  nlohmann::json nodes = nlohmann::json::object();
  nlohmann::json metrics = nlohmann::json::object();
  nlohmann::json recording = nullptr;
  uint64_t refused_foreign_samples = 0;   // step-protocol samples from writers outside the run
};

void MergeStatus(const nlohmann::json& st, const std::string& process, const std::string& how, int exit_code,
                 Outcome& out) {
  if (st.is_null()) return;
  if (st.contains("nodes")) {
    for (auto& [name, n] : st["nodes"].items()) {
      out.nodes[name] = {{"process", process}, {"steps", n.value("steps", 0)}, {"status", n.value("status", "")},
                         {"detail", n.value("detail", "")}, {"exit_status", how}, {"exit_code", exit_code}};
      for (auto& [k, v] : n["metrics"].items()) out.metrics[k] = v;
    }
  }
  out.steps = std::max<uint64_t>(out.steps, st.value("steps", 0));
  out.loop_wall_s = std::max(out.loop_wall_s, st.value("loop_wall_s", 0.0));
  out.refused_foreign_samples += st.value("refused_foreign_samples", uint64_t{0});
}

// Whether a process's status says it saw the whole run: "" if so, else why not (the verdict's check,
// docs/reliability.md: exit 0 is not enough; the clock must have reached the scenario's end, and every
// process must have followed it there and closed its files).
std::string IncompleteStatus(const nlohmann::json& st, const std::string& process, const runtime::Scenario& sc,
                             uint64_t clock_steps) {
  if (!st.is_object()) return "process '" + process + "' wrote no status file";
  if (st.value("result", "") != "completed") {
    return "process '" + process + "' ended with result '" + st.value("result", "") + "'" +
           (st.value("reason", "").empty() ? "" : ": " + st.value("reason", ""));
  }
  if (st.value("sim_time_ns", int64_t{-1}) < sc.duration_ns) {
    return "process '" + process + "' ended at t = " + std::to_string(st.value("sim_time_ns", int64_t{-1}) * 1e-9) +
           " s, before the scenario's end (" + std::to_string(sc.duration_ns * 1e-9) + " s)";
  }
  if (st.value("steps", uint64_t{0}) != clock_steps) {
    return "process '" + process + "' saw " + std::to_string(st.value("steps", uint64_t{0})) + " steps, the clock " +
           std::to_string(clock_steps);
  }
  return "";
}

// The run's id (SATSIM_RUN_ID, set by main for every process of the run).
std::string RunId() {
  const char* v = std::getenv("SATSIM_RUN_ID");
  return v ? v : "";
}

// Whole or absent (a temporary file renamed over it); false, with the reason printed, if it cannot be written.
bool WriteSummary(const runtime::Scenario& sc, const std::string& dir, const std::string& mode, const Outcome& o) {
  const double sim_s = sc.duration_ns * 1e-9;
  nlohmann::json j;
  j["run_id"] = RunId();
  j["scenario"] = sc.name;
  j["scenario_file"] = sc.file;
  j["mode"] = mode;
  j["result"] = o.ok ? "completed" : "failed";
  j["error"] = o.error;
  j["sim_duration_s"] = sim_s;
  j["steps"] = o.steps;
  j["wall_s"] = o.wall_s;
  j["real_time_factor"] = o.wall_s > 0 ? sim_s / o.wall_s : 0.0;
  j["loop_wall_s"] = o.loop_wall_s;
  j["loop_steps_per_second"] = o.loop_wall_s > 0 ? o.steps / o.loop_wall_s : 0.0;
  j["nodes"] = o.nodes;
  j["metrics"] = o.metrics;
  if (!o.recording.is_null()) j["recording"] = o.recording;
  if (o.refused_foreign_samples > 0) j["refused_foreign_samples"] = o.refused_foreign_samples;
  try {
    runtime::WriteFileAtomically(dir + "/summary.json", j.dump(2) + "\n");
    return true;
  } catch (const std::exception& e) {
    spdlog::error("cannot write the summary: {}", e.what());
    std::fprintf(stderr, "satsim: cannot write the summary: %s\n", e.what());
    return false;
  }
}

void PrintSummary(const runtime::Scenario& sc, const std::string& dir, const std::string& mode, const Outcome& o) {
  std::printf("\n%s (%s): %s\n", sc.name.c_str(), mode.c_str(), o.ok ? "completed" : "FAILED");
  if (!o.error.empty()) std::printf("  error: %s\n", o.error.c_str());
  std::printf("  %.1f s of sim time in %llu steps, %.2f s wall (%.0fx real time); step loop %.0f steps/s\n",
              sc.duration_ns * 1e-9, static_cast<unsigned long long>(o.steps), o.wall_s,
              o.wall_s > 0 ? sc.duration_ns * 1e-9 / o.wall_s : 0.0, o.loop_wall_s > 0 ? o.steps / o.loop_wall_s : 0.0);
  for (auto& [name, n] : o.nodes.items()) {
    std::printf("  node %-14s %-10s %8llu steps  %s\n", name.c_str(), n.value("status", "").c_str(),
                static_cast<unsigned long long>(n.value("steps", 0)), n.value("exit_status", "").c_str());
  }
  for (auto& [k, v] : o.metrics.items()) std::printf("  %-32s %s\n", k.c_str(), v.dump().c_str());
  std::printf("  summary: %s/summary.json, logs: %s/logs/\n", dir.c_str(), dir.c_str());
}

int RunInProcess(const runtime::Scenario& sc, const std::string& dir) {
  runtime::InitLogging("satsim:inprocess", dir + "/logs/inprocess.log", spdlog::level::info);
  runtime::InProcessBus bus;
  std::set<std::string> all;
  for (const auto& n : sc.nodes) all.insert(n.name);
  const auto start = Clock::now();
  runtime::Host host(sc, nodes::MakeAllNodes(sc), all, bus, {"inprocess", dir});
  int rc = host.Run();
  Outcome o;
  o.error = host.abort_reason();
  try {
    host.WriteStatus(rc);
  } catch (const std::exception& e) {
    if (rc == 0) rc = 1;
    if (o.error.empty()) o.error = std::string("cannot write the status: ") + e.what();
  }
  o.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  const auto st = ReadStatus(dir, "inprocess");
  MergeStatus(st, "inprocess", "exit " + std::to_string(rc), rc, o);
  if (rc == 0) {
    const std::string incomplete = IncompleteStatus(st, "inprocess", sc, st.is_object() ? st.value("steps", uint64_t{0}) : 0);
    if (!incomplete.empty()) {
      rc = 1;
      o.error = incomplete;
    }
  }
  o.ok = rc == 0;
  if (!WriteSummary(sc, dir, "inprocess", o)) rc = rc == 0 ? 1 : rc, o.ok = false;
  PrintSummary(sc, dir, "inprocess", o);
  return rc;
}

// The discovery server's configuration for this run: UDP on the scenario's host and port only.
std::string WriteDiscoveryServerProfile(const runtime::Scenario& sc, const std::string& dir) {
  fs::create_directories(dir + "/dds");
  const std::string path = dir + "/dds/discovery_server.xml";
  std::ofstream f(path);
  f << R"(<?xml version="1.0" encoding="UTF-8" ?>
<!-- Written by satsim for this run: the Fast DDS discovery server on )" << sc.dds.server_host << ":"
    << sc.dds.server_port << R"( only. -->
<dds>
  <profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>satsim_udp_server</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>)" << sc.dds.server_host << R"(</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="satsim_discovery_server" is_default_profile="true">
      <rtps>
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>satsim_udp_server</transport_id></userTransports>
        <builtin>
          <discovery_config><discoveryProtocol>SERVER</discoveryProtocol></discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>)" << sc.dds.server_host << "</address><port>" << sc.dds.server_port
    << R"(</port></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>)" << sc.dds.server_host << R"(</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
  </profiles>
</dds>
)";
  return path;
}

// The recorder stops after the run: SIGTERM, and time to commit what it still holds.
void StopRecorder(Child& rec) {
  if (rec.pid <= 0 || rec.exited) return;
  kill(rec.pid, SIGCONT);   // a stopped recorder handles nothing until continued
  kill(rec.pid, SIGTERM);
  const auto deadline = Clock::now() + std::chrono::seconds(90);   // it may have a backlog to store (≤ 60 s)
  int status = 0;
  while (Clock::now() < deadline) {
    if (waitpid(rec.pid, &status, WNOHANG) == rec.pid) {
      rec.exited = true;
      rec.how = Describe(status, &rec.exit_code);
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(rec.pid, SIGKILL);
  waitpid(rec.pid, &status, 0);
  rec.exited = true;
  rec.how = Describe(status, &rec.exit_code) + " (killed by the launcher)";
}

// A process's own first error line, as ": <text>", or "".
std::string ErrorOf(pid_t pid) {
  const std::string e = FirstError(pid);
  return e.empty() ? "" : ": " + e;
}

// Runs a command to its end, output to `log`; its exit code.
int RunToEnd(const std::string& exe, const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = Spawn(exe, args, log);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// `satsim run --docker`: every process in its own container of satsim:latest on an internal bridge
// network of this run (no route off the host), discovery through a Fast DDS discovery server container.
// Each container is started attached by `docker run` as a child of the launcher, so the native
// supervision (exit codes, status files, the clock's verdict) is the same; paths are mounted at the same
// absolute paths, so the scenario, its files and DIR read the same inside. docs/docker.md.
struct Docker {
  bool on = false;
  std::string run_id;    // satsim-<run id>: container-name prefix, network name and label value
  std::string network;
  std::vector<std::string> mounts;   // absolute host folders mounted at the same path
  std::string dir;                   // the run's folder (logs)
  bool cleaned = false;
  ~Docker() { CleanUp(); }

  std::string Container(const std::string& process) const { return run_id + "-" + process; }

  // The `docker run` argument list for one process (exe: the executable's name inside the image).
  std::vector<std::string> RunArgs(const std::string& process, const std::string& exe,
                                   const std::vector<std::string>& args) const {
    std::vector<std::string> a = {"run", "--rm", "--init", "--name", Container(process), "--hostname", process,
                                  "--network", network, "--label", "satsim.run=" + run_id};
    for (const auto& m : mounts) {
      a.push_back("-v");
      a.push_back(m + ":" + m);
    }
    // The run's SATSIM_* settings (domain, recorders, log level) go in; the image sets its own profile.
    for (char** e = environ; *e; ++e) {
      const std::string kv = *e;
      if (kv.rfind("SATSIM_", 0) == 0 && kv.rfind("SATSIM_DDS_", 0) != 0 && kv.rfind("SATSIM_DISCOVERY_SERVER", 0) != 0) {
        a.push_back("-e");
        a.push_back(kv);
      }
    }
    a.push_back("-e");
    a.push_back("SATSIM_DISCOVERY_SERVER=" + Container("discovery") + ":11811");
    a.push_back("satsim:latest");
    a.push_back(exe);
    a.insert(a.end(), args.begin(), args.end());
    return a;
  }

  // Removes every container of the run (whatever state it is in) and the network.
  void CleanUp() {
    if (!on || cleaned) return;
    cleaned = true;
    const std::string log = dir + "/logs/docker-cleanup.log";
    RunToEnd("/bin/sh", {"-c", "ids=$(docker ps -aq --filter label=satsim.run=" + run_id +
                                   "); [ -z \"$ids\" ] || docker rm -f $ids; docker network rm " + network},
             log);
  }
};

int RunDistributed(const runtime::Scenario& sc, const std::string& dir_arg, const std::string& scenario_path, bool record,
                   bool docker_mode, double grace_s) {
  const std::string dir = docker_mode ? fs::absolute(dir_arg).lexically_normal().string() : dir_arg;
  runtime::InitLogging("satsim", dir + "/logs/launcher.log", spdlog::level::info);
  Docker docker;
  if (docker_mode) {
    docker.on = true;
    docker.run_id = "satsim-" + RunId();
    docker.network = docker.run_id;
    docker.dir = dir;
    docker.mounts = {fs::path(scenario_path).parent_path().string(), dir};
    for (const auto& n : sc.nodes) {   // files a node names (a replay's recording) outside those folders
      if (n.config["file"]) {
        const fs::path f = fs::absolute(fs::path(scenario_path).parent_path() / n.config["file"].as<std::string>());
        docker.mounts.push_back(f.parent_path().lexically_normal().string());
      }
    }
    std::sort(docker.mounts.begin(), docker.mounts.end());
    docker.mounts.erase(std::unique(docker.mounts.begin(), docker.mounts.end()), docker.mounts.end());
    const std::string script = std::string(SATSIM_SOURCE_DIR) + "/docker/build-images.sh";
    std::printf("[satsim] docker: images (%s)\n", script.c_str());
    std::fflush(stdout);
    if (RunToEnd("/bin/bash", {script, fs::path(BinDir()).parent_path().string()}, dir + "/logs/docker-images.log") != 0) {
      throw std::runtime_error("building the docker images failed (see " + dir + "/logs/docker-images.log)");
    }
    if (RunToEnd("/usr/bin/docker", {"network", "create", "--internal", "--label", "satsim.run=" + docker.run_id,
                                     docker.network},
                 dir + "/logs/docker-network.log") != 0) {
      throw std::runtime_error("cannot create the docker network " + docker.network + " (see logs/docker-network.log)");
    }
    spdlog::info("docker: network {} (internal), containers {}-*", docker.network, docker.run_id);
  }
  // Shared-memory segments of processes that died (a killed run): Fast DDS's own tool removes those whose
  // owners are gone, and only those (docs/reliability.md). Again at the end, for this run's.
  const auto shm_clean = [&](const char* when) {
    if (RunToEnd("/usr/bin/fastdds", {"shm", "clean"}, dir + "/logs/shm-clean-" + when + ".log") != 0) {
      spdlog::warn("fastdds shm clean failed ({}): see logs/shm-clean-{}.log", when, when);
    }
  };
  if (!docker.on) shm_clean("start");
  // Starts one process: natively, or as a container of the run.
  auto start = [&](const std::string& process, const std::string& exe, const std::vector<std::string>& args,
                   const std::string& log) {
    if (!docker.on) return Spawn(exe.front() == '/' ? exe : BinDir() + "/" + exe, args, log);
    return Spawn("/usr/bin/docker", docker.RunArgs(process, fs::path(exe).filename().string(), args), log);
  };
  // Discovery through a Fast DDS discovery server: the launcher runs it for the run, unless
  // SATSIM_EXTERNAL_DISCOVERY_SERVER=1 says one is already there (docker compose runs its own).
  Child server;
  const char* external = std::getenv("SATSIM_EXTERNAL_DISCOVERY_SERVER");
  if (docker.on) {   // containers always discover through a server: no multicast, no fixed addresses
    server.process = "discovery-server";
    server.executable = "fast-discovery-server";
    server.pid = start("discovery", "/usr/bin/fast-discovery-server", {"-i", "0", "-p", "11811"},
                       dir + "/logs/discovery-server.log");
    spdlog::info("started the discovery server container {}", docker.Container("discovery"));
  } else if (sc.dds.discovery == "server" && !(external && std::string(external) == "1")) {
    server.process = "discovery-server";
    server.executable = "fast-discovery-server";
    const std::string xml = WriteDiscoveryServerProfile(sc, dir);
    server.pid = Spawn("/usr/bin/fast-discovery-server", {"-x", xml}, dir + "/logs/discovery-server.log");
    spdlog::info("started the discovery server on {}:{} (pid {})", sc.dds.server_host, sc.dds.server_port, server.pid);
  }
  // The recorder first: every process's writers then wait for its readers (SATSIM_RECORDERS).
  Child recorder;
  recorder.process = "recorder";
  recorder.executable = "satsim-record";
  if (record) {
    setenv("SATSIM_RECORDERS", "1", 1);
    // Lockstep: every node process taps its own writes and ships them in batches to the recorder
    // (SATSIM_RECORD_TAP), instead of the recorder reading every topic: a reader of every topic slowed
    // the loop by a quarter or more (docs/recording.md). Paced runs: the recorder reads the topics.
    std::vector<std::string> rec_args = {"--scenario", scenario_path, "--out", dir + "/record.db"};
    if (sc.mode == runtime::TimeMode::kLockstep) {
      rec_args.push_back("--taps");
      setenv("SATSIM_RECORD_TAP", "1", 1);
    } else {
      unsetenv("SATSIM_RECORD_TAP");
    }
    recorder.pid = start("recorder", "satsim-record", rec_args, dir + "/logs/recorder.log");
    spdlog::info("started satsim-record (pid {}): {}/record.db", recorder.pid, dir);
  } else {
    unsetenv("SATSIM_RECORDERS");
    unsetenv("SATSIM_RECORD_TAP");
  }
  std::vector<Child> children;
  for (const auto& process : sc.Processes()) {
    Child c;
    c.process = process;
    for (const auto& n : sc.nodes) {
      if (n.process == process) {
        c.nodes.push_back(n.name);
        c.executable = nodes::ExecutableForKind(n.kind);
      }
    }
    children.push_back(c);
  }
  const auto start_time = Clock::now();
  for (auto& c : children) {
    c.pid = start(c.process, c.executable, {"--scenario", scenario_path, "--process", c.process, "--out", dir},
                  dir + "/logs/" + c.process + ".log");
    spdlog::info("started {} for process '{}' (pid {}, nodes: {})", c.executable, c.process, c.pid,
                 fmt::join(c.nodes, ", "));
  }
  const std::string clock_process = sc.ClockNode().process;
  Clock::time_point clock_done{};
  std::string error;
  bool interrupted = false;
  auto last_show = Clock::now();
  while (true) {
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0 && pid == recorder.pid) {
      recorder.exited = true;
      recorder.how = Describe(status, &recorder.exit_code);
      spdlog::warn("the recorder ended early ({}): the recording is incomplete (see logs/recorder.log)", recorder.how);
    }
    if (pid > 0 && pid == server.pid) {
      server.exited = true;
      server.how = Describe(status, &server.exit_code);
      if (error.empty()) error = "the discovery server ended with " + server.how + " (see logs/discovery-server.log)";
      spdlog::error("{}", error);
    }
    if (pid > 0) {
      for (auto& c : children) {
        if (c.pid != pid) continue;
        c.exited = true;
        c.how = Describe(status, &c.exit_code);
        if (docker.on && c.exit_code > 128 && c.exit_code < 160) {   // docker run: 128 + the container's signal
          c.how += " (its container " + docker.Container(c.process) + " got signal " + std::to_string(c.exit_code - 128) +
                   ": stopped or killed)";
        }
        spdlog::info("process '{}' ended: {}", c.process, c.how);
        if (c.exit_code != 0 && error.empty()) {
          bool all_continue = true;
          for (const auto& n : c.nodes) all_continue &= sc.FindNode(n)->on_loss == runtime::LossPolicy::kContinue;
          const auto st = ReadStatus(dir, c.process);
          // The status file's reason; without one (it could not be written), the process's first error line.
          std::string reason = st.is_object() ? st.value("reason", "") : "";
          if (reason.empty()) {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));   // its output's last bytes
            reason = FirstError(c.pid);
          }
          const std::string msg = "process '" + c.process + "' (nodes: " + fmt::format("{}", fmt::join(c.nodes, ", ")) +
                                  ") ended with " + c.how + (reason.empty() ? "" : ": " + reason);
          if (all_continue && c.process != clock_process) {
            spdlog::warn("{}; the scenario says continue without it", msg);
          } else {
            error = msg;
            spdlog::error("{}", error);
          }
        }
      }
    }
    bool all_done = true;
    for (const auto& c : children) all_done &= c.exited;
    if (all_done || !error.empty()) break;
    // After the clock has finished, every process has the grace period to exit; one that hangs is named.
    for (const auto& c : children) {
      if (c.process == clock_process && c.exited && clock_done == Clock::time_point{}) clock_done = Clock::now();
    }
    if (clock_done != Clock::time_point{} && Clock::now() - clock_done > std::chrono::duration<double>(grace_s)) {
      std::string hung;
      for (const auto& c : children) {
        if (!c.exited) hung += (hung.empty() ? "" : ", ") + ("'" + c.process + "' (pid " + std::to_string(c.pid) + ")");
      }
      error = "process(es) " + hung + " did not exit within " + fmt::format("{:g}", grace_s) +
              " s after the clock finished: killed";
      spdlog::error("{}", error);
      break;
    }
    if (g_signal) {
      interrupted = true;
      error = std::string("interrupted by ") + strsignal(g_signal.load());
      spdlog::warn("{}: stopping every process", error);
      break;
    }
    if (Clock::now() - last_show > std::chrono::milliseconds(500)) {
      ShowProgress(dir, start_time, false);
      last_show = Clock::now();
    }
    if (pid <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // After a failure, give the others a moment to report the clock's verdict, then stop them.
  if (!error.empty() && !interrupted) {
    const auto grace = Clock::now() + std::chrono::seconds(1);
    while (Clock::now() < grace) {
      bool all_done = true;
      for (auto& c : children) {
        int status = 0;
        if (!c.exited && waitpid(c.pid, &status, WNOHANG) == c.pid) {
          c.exited = true;
          c.how = Describe(status, &c.exit_code);
        }
        all_done &= c.exited;
      }
      if (all_done) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  StopAll(children);
  StopRecorder(recorder);
  if (server.pid > 0) {
    std::vector<Child> s{server};
    StopAll(s);
  }
  docker.CleanUp();
  if (!docker.on) shm_clean("end");
  ShowProgress(dir, start_time, true);
  Outcome o;
  o.wall_s = std::chrono::duration<double>(Clock::now() - start_time).count();
  bool all_clean = true;
  const auto clock_status = ReadStatus(dir, clock_process);
  const uint64_t clock_steps = clock_status.is_object() ? clock_status.value("steps", uint64_t{0}) : 0;
  for (const auto& c : children) {
    const auto st = ReadStatus(dir, c.process);
    MergeStatus(st, c.process, c.how, c.exit_code, o);
    if (error.empty() && c.exit_code == 0) {
      // Exit 0 is not enough: the process must have followed the clock to the scenario's end.
      const std::string incomplete = IncompleteStatus(st, c.process, sc, clock_steps);
      if (!incomplete.empty()) {
        error = incomplete;
        spdlog::error("{}", error);
      }
    }
    for (const auto& n : c.nodes) {
      if (!o.nodes.contains(n)) {
        o.nodes[n] = {{"process", c.process}, {"steps", 0}, {"status", "no-status"}, {"exit_status", c.how},
                      {"exit_code", c.exit_code}};
      }
    }
    if (c.exit_code != 0) all_clean = false;
    if (error.empty() && c.exit_code != 0 && st.is_object()) error = st.value("reason", "");
  }
  if (error.empty() && !all_clean) error = "a process ended with a non-zero status";
  if (record) {
    o.recording = {{"file", dir + "/record.db"}, {"exit_status", recorder.how}, {"complete", recorder.exit_code == 0}};
    if (recorder.exit_code != 0 && error.empty()) {
      // The recording is part of the run's output: a run whose recording stopped did not complete.
      error = "the recording is incomplete: satsim-record ended with " + recorder.how + ErrorOf(recorder.pid);
      spdlog::error("{}", error);
    }
    // How the recorder read the run (taps | reliable), and what it missed, as it counted it.
    try {
      const recorder::RecordingReader rec(dir + "/record.db");
      o.recording["readers"] = rec.Meta("readers");
      const std::string lost = rec.Meta("lost_samples");
      if (!lost.empty()) o.recording["lost_samples"] = std::stoull(lost);
      if (!lost.empty() && lost != "0") spdlog::warn("the recording lacks {} samples (recorder log)", lost);
      const std::string unfinished = rec.Meta("taps_unfinished");
      if (!unfinished.empty()) {
        o.recording["taps_unfinished"] = unfinished;
        spdlog::warn("the recording may lack the last samples of process(es) {} (no final tap batch)", unfinished);
      }
      // Lockstep runs lose nothing by design; paced runs' data topics are best effort (docs/recording.md).
      const bool lost_any = !lost.empty() && lost != "0" && sc.mode == runtime::TimeMode::kLockstep;
      if ((lost_any || !unfinished.empty()) && error.empty()) {
        error = "the recording is incomplete: " +
                (lost_any ? lost + " samples never reached the recorder" : "no final tap batch from " + unfinished);
      }
      if (rec.Meta("run_id") != RunId() && error.empty()) {
        error = "the recording is of run '" + rec.Meta("run_id") + "', not of this run '" + RunId() + "'";
      }
    } catch (const std::exception& e) {
      // A recorder that died leaves no count; its exit status says so.
      if (error.empty()) error = std::string("the recording cannot be read: ") + e.what();
    }
    o.recording["complete"] = o.recording["complete"].get<bool>() && error.empty();
  }
  o.ok = error.empty() && all_clean;
  o.error = error;
  const std::string mode = docker.on ? "docker" : "distributed";
  if (!WriteSummary(sc, dir, mode, o)) o.ok = false;
  PrintSummary(sc, dir, mode, o);
  if (o.ok) return 0;
  return interrupted ? 130 : 1;
}

}  // namespace

// satsim info FILE: what a recording holds.
int PrintInfo(const std::string& file) {
  try {
    const recorder::RecordingReader r(file);
    std::printf("%s: recording of '%s' (%s), epoch %s, domain %s\n", file.c_str(), r.Meta("scenario").c_str(),
                r.Meta("scenario_file").c_str(), r.Meta("epoch_utc").c_str(), r.Meta("domain_id").c_str());
    std::printf("%-40s %-36s %-8s %10s %14s %14s %10s\n", "topic", "type", "qos", "messages", "first [s]", "last [s]",
                "rate [Hz]");
    uint64_t total = 0;
    for (const auto& t : r.Topics()) {
      const auto s = r.Stats(t.id);
      total += s.count;
      const double span = (s.last_ns - s.first_ns) * 1e-9;
      std::printf("%-40s %-36s %-8s %10llu %14.3f %14.3f %10.3f\n", t.name.c_str(), t.type_name.c_str(), t.qos.c_str(),
                  static_cast<unsigned long long>(s.count), s.first_ns * 1e-9, s.last_ns * 1e-9,
                  span > 0 && s.count > 1 ? (s.count - 1) / span : 0.0);
    }
    std::printf("%llu messages\n", static_cast<unsigned long long>(total));
    if (!r.indexed()) {
      std::printf("no index by topic and time: the recorder did not close the file (killed?); reading works, slower\n");
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim info: %s\n", e.what());
    return 2;
  }
}

// The scenario's figures: each gnuplot script runs with `dir` set to the run's folder and writes PNGs to
// DIR/plots/. A failing script is reported; the run's result stands.
void MakePlots(const runtime::Scenario& sc, const std::string& dir) {
  if (sc.plots.empty()) return;
  std::error_code ec;
  fs::create_directories(dir + "/plots", ec);
  for (const auto& script : sc.plots) {
    const std::string log = dir + "/logs/plot-" + fs::path(script).stem().string() + ".log";
    // (No shell: gnuplot gets its arguments as they are. In its single-quoted string a quote is doubled.)
    std::string quoted;
    for (char c : fs::absolute(dir).string()) quoted += c == '\'' ? std::string("''") : std::string(1, c);
    const pid_t pid = Spawn("/usr/bin/gnuplot", {"-e", "dir='" + quoted + "'", script}, log);
    int status = 0;
    waitpid(pid, &status, 0);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      std::printf("  plots: %s -> %s/plots/\n", script.c_str(), dir.c_str());
    } else {
      std::printf("  plots: %s FAILED (see %s)\n", script.c_str(), log.c_str());
    }
  }
}

// satsim plot DIR: the scenario's figures from the run's recording. The nodes that only consume (the
// evaluators, which write the figures' data) run again in this process, fed by a replay of every other
// node from DIR/record.db; then the scenario's gnuplot scripts run. Their metrics are compared with the
// run's summary.json.
int PlotFromRecording(const std::string& dir, std::string scenario_path) {
  const std::string db = dir + "/record.db";
  try {
    std::string recorded_scenario;
    {
      const recorder::RecordingReader rec(db);
      recorded_scenario = rec.Meta("scenario_file");
    }
    if (scenario_path.empty()) scenario_path = recorded_scenario;
    runtime::Scenario sc = runtime::LoadScenario(scenario_path);
    nodes::ValidateScenario(sc);
    runtime::Scenario replayed = sc;
    replayed.nodes.clear();
    std::vector<std::string> producers, sinks;
    std::set<std::string> names;
    for (const auto& spec : sc.nodes) {
      names.insert(spec.name);
      (nodes::MakeNode(spec, sc)->outputs().empty() ? sinks : producers).push_back(spec.name);
    }
    runtime::NodeSpec rp;
    rp.name = names.count("replay") ? "recording" : "replay";
    rp.kind = "replay";
    rp.process = "inprocess";
    rp.config["name"] = rp.name;
    rp.config["kind"] = rp.kind;
    rp.config["file"] = fs::absolute(db).string();
    for (const auto& p : producers) rp.config["nodes"].push_back(p);
    replayed.nodes.push_back(rp);
    for (const auto& spec : sc.nodes) {
      if (std::find(sinks.begin(), sinks.end(), spec.name) != sinks.end()) replayed.nodes.push_back(spec);
    }
    fs::create_directories(dir + "/logs");
    runtime::InitLogging("satsim:plot", dir + "/logs/plot.log", spdlog::level::info);
    std::printf("%s: replaying %zu node(s) from %s into %zu evaluator(s)\n", sc.name.c_str(), producers.size(),
                db.c_str(), sinks.size());
    if (!sinks.empty()) {
      runtime::InProcessBus bus;
      std::set<std::string> all;
      for (const auto& n : replayed.nodes) all.insert(n.name);
      std::vector<std::unique_ptr<runtime::Node>> built;
      for (const auto& spec : replayed.nodes) built.push_back(nodes::MakeNode(spec, replayed));
      runtime::Host host(replayed, std::move(built), all, bus, {"plot", dir});
      const int rc = host.Run();
      if (rc != 0) throw std::runtime_error("the replay failed: " + host.abort_reason());
      nlohmann::json run_metrics = nlohmann::json::object();
      std::ifstream sf(dir + "/summary.json");
      if (sf) run_metrics = nlohmann::json::parse(sf, nullptr, false).value("metrics", nlohmann::json::object());
      int differ = 0, compared = 0;
      for (const auto& sink : sinks) {
        for (auto& [k, v] : host.reports().at(sink).metrics.items()) {
          const bool same = !run_metrics.contains(k) || run_metrics[k] == v;
          if (run_metrics.contains(k)) ++compared;
          differ += !same;
          std::printf("  %-32s %s%s\n", k.c_str(), v.dump().c_str(),
                      same ? "" : ("   (the run's summary.json: " + run_metrics[k].dump() + ")").c_str());
        }
      }
      std::printf("  metrics: %d of %d equal to the run's summary.json\n", compared - differ, compared);
    }
    MakePlots(sc, dir);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim plot: %s\n", e.what());
    return 2;
  }
}

int main(int argc, char** argv) {
  CLI::App app{"satsim: a distributed satellite simulator"};
  app.require_subcommand(1);
  std::string scenario_path, out_dir;
  bool inprocess = false, no_plots = false, no_record = false;
  auto* run = app.add_subcommand("run", "run a scenario");
  run->add_option("scenario", scenario_path, "scenario YAML file")->required();
  run->add_option("--out", out_dir, "output folder (created)")->required();
  run->add_flag("--inprocess", inprocess, "run every node wired in this one process");
  run->add_flag("--no-plots", no_plots, "skip the scenario's plots");
  run->add_flag("--no-record", no_record, "do not record the run's DDS traffic into DIR/record.db");
  std::string run_id;
  run->add_option("--run-id", run_id, "the run's id (default: a random one; docs/reliability.md)");
  double grace_s = 10;
  run->add_option("--grace-s", grace_s, "how long every process may take to exit after the clock has finished")
      ->check(CLI::Range(0.5, 600.0));
  bool docker_mode = false;
  auto* inprocess_flag = run->get_option("--inprocess");
  run->add_flag("--docker", docker_mode, "every process in its own container (docker/build-images.sh builds the images)")
      ->excludes(inprocess_flag);
  std::string info_file;
  auto* info = app.add_subcommand("info", "topics, types, counts, time span and rates of a recording");
  info->add_option("file", info_file, "recording (record.db)")->required();
  std::string plot_dir, plot_scenario;
  auto* plot = app.add_subcommand("plot", "the scenario's figures (DIR/plots/*.png) from the run's recording");
  plot->add_option("dir", plot_dir, "run folder holding record.db")->required();
  plot->add_option("--scenario", plot_scenario, "scenario file (default: the one the recording names)");
  auto* validate = app.add_subcommand("validate", "check a scenario without running it");
  validate->add_option("scenario", scenario_path, "scenario YAML file")->required();
  CLI11_PARSE(app, argc, argv);

  if (*info) return PrintInfo(info_file);
  if (*plot) return PlotFromRecording(plot_dir, plot_scenario);
  runtime::Scenario sc;
  try {
    sc = runtime::LoadScenario(scenario_path);
    nodes::ValidateScenario(sc);
    runtime::EffectiveDomainId(sc);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim: invalid scenario: %s\n", e.what());
    return 2;
  }
  if (*validate) {
    std::printf("%s: valid (%zu nodes, %zu processes, %.1f s)\n", scenario_path.c_str(), sc.nodes.size(),
                sc.Processes().size(), sc.duration_ns * 1e-9);
    return 0;
  }
  for (char c : out_dir) {
    if (static_cast<unsigned char>(c) < 0x20) {
      std::fprintf(stderr, "satsim: --out '%s' has a control character\n", out_dir.c_str());
      return 2;
    }
  }
  // The run's id: every participant of the run is in its partition (docs/reliability.md).
  try {
    if (run_id.empty()) run_id = runtime::NewRunId();
    runtime::CheckRunId(run_id, "--run-id");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim: %s\n", e.what());
    return 2;
  }
  setenv("SATSIM_RUN_ID", run_id.c_str(), 1);
  std::printf("[satsim] run %s of %s (domain %d)\n", run_id.c_str(), sc.name.c_str(), runtime::EffectiveDomainId(sc));
  std::fflush(stdout);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::error_code ec;
  fs::create_directories(out_dir + "/logs", ec);
  if (ec) {
    std::fprintf(stderr, "satsim: cannot create %s: %s\n", out_dir.c_str(), ec.message().c_str());
    return 2;
  }
  fs::remove_all(out_dir + "/status", ec);
  fs::remove(out_dir + "/progress", ec);
  const std::string abs_scenario = fs::absolute(scenario_path).string();
  try {
    const int rc = inprocess ? RunInProcess(sc, out_dir) : RunDistributed(sc, out_dir, abs_scenario, !no_record, docker_mode, grace_s);
    if (rc == 0 && !no_plots) MakePlots(sc, out_dir);
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim: %s\n", e.what());
    return 1;
  }
}
