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
#include <sstream>
#include <thread>

#include "launcher/docker_mode.h"
#include "launcher/reaper.h"
#include "launcher/recording_commands.h"
#include "launcher/security_setup.h"
#include "launcher/supervisor.h"
#include "launcher/verdict.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/run_id.h"
#include "satsim/runtime/files.h"
#include "satsim/runtime/host.h"
#include "satsim/runtime/inprocess_bus.h"
#include "satsim/runtime/log.h"
#if SATSIM_WITH_DDS
#include <sys/statvfs.h>

#include "satsim/runtime/dds_bus.h"
#endif

using namespace satsim;
namespace fs = std::filesystem;
using namespace satsim::launcher;

namespace {

std::atomic<int> g_signal{0};
void OnSignal(int sig) { g_signal = sig; }

// Whether the scenario has external nodes, which `where` cannot host (they join over this host's DDS); if so
// says which and why on stderr.
bool RefuseExternalNodes(const runtime::Scenario& sc, const char* where, const char* without) {
  std::string ext;
  for (const auto& n : sc.nodes) {
    if (n.external) ext += (ext.empty() ? "'" : ", '") + n.name + "'";
  }
  if (ext.empty()) return false;
  std::fprintf(stderr, "satsim: node(s) %s are external (a program satsim does not start joins the run over DDS on "
                       "this host): %s cannot host them; run without %s\n", ext.c_str(), where, without);
  return true;
}

int RunInProcess(const runtime::Scenario& sc, const std::string& dir) {
  runtime::InitLogging("satsim:inprocess", dir + "/logs/inprocess.log", spdlog::level::info);
  if (!sc.dds.security_dir.empty()) {
    spdlog::info("in one process: no DDS participant, dds.security_dir ({}) is not used", sc.dds.security_dir);
  }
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

#if SATSIM_WITH_DDS
// Before a native run starts: whether /dev/shm can hold the shared memory of every DDS participant the launcher
// starts (each scenario process, the recorder, the console, the discovery server). Fast DDS maps its segments
// before it writes them, so a participant that finds /dev/shm full dies of SIGBUS at its first sample, with no
// message; this says why beforehand. (Other users of /dev/shm may still fill it during the run.)
void CheckSharedMemory(const runtime::Scenario& sc, bool record, bool console, bool server) {
  const uint64_t per = runtime::SharedMemoryPerParticipant(sc.dds.discovery);
  if (per == 0) return;   // (a profile without shared memory)
  int participants = (record ? 1 : 0) + (console ? 1 : 0) + (server ? 1 : 0);
  for (const auto& p : sc.Processes()) participants += sc.IsExternalProcess(p) ? 0 : 1;
  struct statvfs st{};
  if (statvfs("/dev/shm", &st) != 0) {
    spdlog::warn("cannot check the free space of /dev/shm ({}): Fast DDS's shared memory needs {:.1f} MiB",
                 std::strerror(errno), participants * per / 1048576.0);
    return;
  }
  const uint64_t free_bytes = uint64_t{st.f_bavail} * st.f_frsize, need = participants * per;
  spdlog::info("/dev/shm: {:.1f} MiB free, {} DDS participants need about {:.1f} MiB", free_bytes / 1048576.0,
               participants, need / 1048576.0);
  if (free_bytes >= need) return;
  throw std::runtime_error(fmt::format(
      "/dev/shm has {:.1f} MiB free, and the {} DDS participants of this run need about {:.1f} MiB of shared memory "
      "({:.2f} MiB each: the segment_size of the shared-memory transport in {}, with its port); free /dev/shm or "
      "make it larger (mount -o remount,size=... /dev/shm; in a container: docker run --shm-size)",
      free_bytes / 1048576.0, participants, need / 1048576.0, per / 1048576.0, runtime::DdsProfilePath()));
}
#endif

// The discovery server's configuration for this run: UDP on the scenario's host and port only.
std::string WriteDiscoveryServerProfile(const runtime::Scenario& sc, const std::string& dir) {
  fs::create_directories(dir + "/dds");
  const std::string path = dir + "/dds/discovery_server.xml";
  std::ostringstream f;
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
  runtime::WriteFileAtomically(path, f.str());   // (checked: a full disk is an error, not a broken server)
  return path;
}


// The live console (docs/console.md), started before the run so that a port in use stops it before anything
// else has started: running once it has printed its address. Its end, if it ends early, is only logged.
Child StartConsole(const runtime::Scenario& sc, const std::string& dir, const std::string& scenario_path, bool record,
                   int port) {
  Child c;
  c.process = "console";
  c.executable = "satsim-console";
  std::vector<std::string> args = {"--scenario", scenario_path, "--port", std::to_string(port)};
  // Lockstep runs that record: the node processes' taps (the run has no reader per topic for it to slow).
  if (record && sc.mode == runtime::TimeMode::kLockstep) args.push_back("--taps");
  const std::string log = dir + "/logs/console.log";
  c.pid = Spawn(BinDir() + "/satsim-console", args, log);
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  while (Clock::now() < deadline) {
    int status = 0;
    if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
      c.exited = true;
      c.how = Describe(status, &c.exit_code);
      const std::string reason = FirstError(c.pid);
      throw std::runtime_error("the console ended at start-up with " + c.how + (reason.empty() ? "" : ": " + reason) +
                               " (see " + log + ")");
    }
    std::ifstream in(log);
    std::string line;
    while (std::getline(in, line)) {
      const auto at = line.find("http://127.0.0.1:");
      if (line.rfind("[satsim-console]", 0) == 0 && at != std::string::npos) {
        std::printf("[satsim] console: %s\n", line.substr(at, line.find(' ', at) - at).c_str());
        std::fflush(stdout);
        spdlog::info("started satsim-console (pid {}): {}", c.pid, line);
        return c;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(c.pid, SIGKILL);
  throw std::runtime_error("the console did not start within 20 s (see " + log + ")");
}

int RunDistributed(const runtime::Scenario& sc, const std::string& dir_arg, const std::string& scenario_path, bool record,
                   bool docker_mode, double grace_s, int console_port) {
  const std::string dir = docker_mode ? fs::absolute(dir_arg).lexically_normal().string() : dir_arg;
  runtime::InitLogging("satsim", dir + "/logs/launcher.log", spdlog::level::info);
  // DDS Security: every identity the run needs checked before anything starts (docs/security.md).
  // (Absolute in docker mode: the containers see the host's paths, not the launcher's working directory.)
  const std::string secdir = docker_mode && !sc.dds.security_dir.empty()
                                 ? fs::absolute(sc.dds.security_dir).lexically_normal().string()
                                 : sc.dds.security_dir;
  std::map<std::string, std::string> identities;
  if (!secdir.empty()) {
    identities = CheckSecurityDir(sc, secdir, record, sc.dds.discovery == "server", console_port >= 0);
    std::printf("[satsim] secured run: %zu identities from %s\n", identities.size(), secdir.c_str());
    std::fflush(stdout);
    spdlog::info("secured run: identities of {} from {}", fmt::join(sc.Processes(), ", "), secdir);
  }
  // Each process gets its own identity (SATSIM_IDENTITY), and only that; unsecured runs none.
  const auto identity_for = [&](const std::string& role) {
    if (secdir.empty()) unsetenv("SATSIM_IDENTITY");
    else setenv("SATSIM_IDENTITY", (secdir + "/" + role).c_str(), 1);
  };
  // (Declared before the docker state: stopped after it has cleaned up.)
  struct ReaperGuard {
    pid_t pid = -1;
    ~ReaperGuard() { StopReaper(pid); }
  } reaper;
  Docker docker;
  if (docker_mode) {
    docker.on = true;
    docker.run_id = "satsim-" + RunId();
    docker.network = docker.run_id;
    docker.dir = dir;
    docker.mounts = {fs::path(scenario_path).parent_path().string(), dir};
    docker.security_dir = secdir;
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
    if (RunToEnd("/usr/bin/docker", docker.HolderArgs(), dir + "/logs/docker-holder.log") != 0) {
      throw std::runtime_error("cannot start the container " + docker.Container("net") +
                               " that holds the run's network and IPC namespace (see logs/docker-holder.log)");
    }
    spdlog::info("docker: network {} (internal), containers {}-* in the namespaces of {}", docker.network,
                 docker.run_id, docker.Container("net"));
  }
  // Whatever happens to this launcher (SIGKILL too), the reaper removes the run's containers, network and
  // shared-memory segments after it (docs/reliability.md).
  reaper.pid = StartReaper({dir, docker.on ? docker.CleanUpCommand() : ""});
  if (reaper.pid < 0) throw std::runtime_error("cannot start the reaper (fork failed)");
  // Shared-memory segments of processes that died (a killed run): Fast DDS's own tool removes those whose
  // owners are gone, and only those (docs/reliability.md). Again at the end, for this run's.
  const auto shm_clean = [&](const char* when) {
    if (RunToEnd("/usr/bin/fastdds", {"shm", "clean"}, dir + "/logs/shm-clean-" + when + ".log") != 0) {
      spdlog::warn("fastdds shm clean failed ({}): see logs/shm-clean-{}.log", when, when);
    }
  };
  if (!docker.on) shm_clean("start");
  // Discovery through a Fast DDS discovery server: the launcher runs it for the run, unless
  // SATSIM_EXTERNAL_DISCOVERY_SERVER=1 says one is already there (docker compose runs its own).
  const char* external = std::getenv("SATSIM_EXTERNAL_DISCOVERY_SERVER");
  const bool starts_server = sc.dds.discovery == "server" && !(external && std::string(external) == "1");
#if SATSIM_WITH_DDS
  if (!docker.on) CheckSharedMemory(sc, record, console_port >= 0, starts_server);
#endif
  // Starts one process: natively, or as a container of the run.
  auto start = [&](const std::string& process, const std::string& exe, const std::vector<std::string>& args,
                   const std::string& log) {
    if (!docker.on) return Spawn(exe.front() == '/' ? exe : BinDir() + "/" + exe, args, log);
    return Spawn("/usr/bin/docker", docker.RunArgs(process, fs::path(exe).filename().string(), args), log);
  };
  Child server;
  // (In docker mode too: the server's container is in the run's network namespace, on its 127.0.0.1.)
  if (starts_server) {
    server.process = "discovery-server";
    server.executable = "fast-discovery-server";
    const std::string xml = WriteDiscoveryServerProfile(sc, dir);
    server.pid = start("discovery", "/usr/bin/fast-discovery-server", {"-x", xml}, dir + "/logs/discovery-server.log");
    spdlog::info("started the discovery server on {}:{} (pid {})", sc.dds.server_host, sc.dds.server_port, server.pid);
  }
  Child console;
  if (console_port >= 0) {
    identity_for("console");
    console = StartConsole(sc, dir, scenario_path, record, console_port);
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
      // The console reads the taps too: a tap ships its first batch only when both have matched it (else the
      // console's match let the first batch out before the recorder's, which then lacked its first samples).
      setenv("SATSIM_TAP_READERS", console.pid > 0 ? "2" : "1", 1);
    } else {
      unsetenv("SATSIM_RECORD_TAP");
    }
    identity_for("recorder");
    recorder.pid = start("recorder", "satsim-record", rec_args, dir + "/logs/recorder.log");
    spdlog::info("started satsim-record (pid {}): {}/record.db", recorder.pid, dir);
  } else {
    unsetenv("SATSIM_RECORDERS");
    unsetenv("SATSIM_RECORD_TAP");
    unsetenv("SATSIM_TAP_READERS");
  }
  std::vector<Child> children;
  for (const auto& process : sc.Processes()) {
    if (sc.IsExternalProcess(process)) {
      // Started by someone else: the clock waits for it (runtime.external_wait_s) and names it if it is missing.
      std::string names;
      for (const auto& n : sc.nodes) {
        if (n.process == process) names += (names.empty() ? "" : ", ") + n.name;
      }
      std::printf("[satsim] waiting up to %.0f s for the external process '%s' (nodes: %s): domain %d, partition %s, "
                  "USER_DATA satsim.run=%s;process=%s;scenario=%s (docs/hardware.md)\n",
                  sc.StartupWaitS(), process.c_str(), names.c_str(), runtime::EffectiveDomainId(sc),
                  runtime::RunPartition(RunId()).c_str(), RunId().c_str(), process.c_str(), sc.name.c_str());
      std::fflush(stdout);
      spdlog::info("process '{}' is external (nodes: {}): not started here", process, names);
      continue;
    }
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
    identity_for(c.process);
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
    if (pid > 0 && pid == reaper.pid) {
      reaper.pid = -1;
      int code = 0;
      spdlog::warn("the reaper ended early ({}): a killed launcher would leave its run behind", Describe(status, &code));
    }
    if (pid > 0 && pid == recorder.pid) {
      recorder.exited = true;
      recorder.how = Describe(status, &recorder.exit_code);
      spdlog::warn("the recorder ended early ({}): the recording is incomplete (see logs/recorder.log)", recorder.how);
    }
    if (pid > 0 && pid == console.pid) {
      console.exited = true;
      console.how = Describe(status, &console.exit_code);
      spdlog::warn("the console ended during the run ({}): see logs/console.log; the run goes on", console.how);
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
        all_done &= c.exited || IsStopped(c.pid);   // (a hung process will not report: it is stopped below)
      }
      if (all_done) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  StopAll(children, grace_s);
  if (console.pid > 0 && !console.exited) {
    std::vector<Child> c{console};
    StopAll(c, grace_s);
  }
  StopRecorder(recorder);
  if (server.pid > 0) {
    std::vector<Child> s{server};
    StopAll(s, grace_s);
  }
  docker.CleanUp();
  if (!docker.on) shm_clean("end");
  StopReaper(reaper.pid);
  reaper.pid = -1;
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
  for (const auto& n : sc.nodes) {   // (its program's own status is its own: satsim knows it joined and kept time)
    if (n.external) o.nodes[n.name] = {{"process", n.process}, {"status", "external"}, {"exit_status", "not started by satsim"}};
  }
  if (error.empty() && !all_clean) error = "a process ended with a non-zero status";
  if (record) {
    const bool fine_before = error.empty();
    CheckRecording(sc, dir, recorder.exit_code, recorder.how, ErrorOf(recorder.pid), error, o);
    if (fine_before && !error.empty() && recorder.was_stopped) {
      error += " (the recorder was stopped, state T, when the run ended: it read nothing while stopped)";
    }
  }
  o.ok = error.empty() && all_clean;
  o.error = error;
  const std::string mode = docker.on ? "docker" : "distributed";
  if (!secdir.empty()) {   // (names and subjects only: no key, no path inside an identity folder)
    o.security = {{"secured", true}, {"security_dir", secdir}, {"identities", identities}};
  }
  if (!WriteSummary(sc, dir, mode, o)) o.ok = false;
  PrintSummary(sc, dir, mode, o);
  if (o.ok) return 0;
  return interrupted ? 130 : 1;
}

}  // namespace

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
  std::string console_port_text;
  auto* console_opt = run->add_option("--console", console_port_text,
                                      "a live console (docs/console.md) on 127.0.0.1:PORT (default 8765): the page at "
                                      "http://127.0.0.1:PORT/ and the Foxglove WebSocket protocol")
                          ->expected(0, 1);
  console_opt->excludes(inprocess_flag);
  run->add_flag("--docker", docker_mode, "every process in its own container (docker/build-images.sh builds the images)")
      ->excludes(inprocess_flag)
      ->excludes(console_opt);
  std::string security_dir;
  auto* security_opt = run->add_option("--security", security_dir,
                                       "a secured run (DDS Security, docs/security.md): the folder of `satsim security "
                                       "init`; overrides the scenario's dds.security_dir");
  security_opt->excludes(inprocess_flag);
  auto* security = app.add_subcommand("security", "DDS Security: certificates, identities and permissions (docs/security.md)");
  security->require_subcommand(1);
  auto* sec_init = security->add_subcommand(
      "init", "make (or complete) a security folder: two CAs, an identity and permissions per role of the scenarios, "
              "the operator's and the observer's");
  std::string sec_init_dir;
  std::vector<std::string> sec_init_scenarios;
  sec_init->add_option("dir", sec_init_dir, "the security folder (created; an existing one keeps its CAs)")->required();
  sec_init->add_option("--scenario", sec_init_scenarios,
                       "a scenario whose roles to add (repeatable; default: every scenario in the source tree's scenarios/)");
  std::string info_file;
  auto* info = app.add_subcommand("info", "topics, types, counts, time span and rates of a recording");
  info->add_option("file", info_file, "recording (record.db)")->required();
  std::string console_file;
  int console_file_port = 8765;
  double console_speed = 1000;
  auto* console_cmd = app.add_subcommand("console", "the console of a finished run: its recording played back, with a "
                                                    "time slider (docs/console.md)");
  console_cmd->add_option("file", console_file, "recording (DIR/record.db)")->required();
  console_cmd->add_option("port", console_file_port, "port on 127.0.0.1 (default 8765; 0: any free one)")
      ->check(CLI::Range(0, 65535));
  console_cmd->add_option("--speed", console_speed, "playback speed [sim s per s] (default 1000)")->check(CLI::Range(1e-3, 1e7));
  std::string plot_dir, plot_scenario;
  auto* plot = app.add_subcommand("plot", "the scenario's figures (DIR/plots/*.png) from the run's recording");
  plot->add_option("dir", plot_dir, "run folder holding record.db")->required();
  plot->add_option("--scenario", plot_scenario, "scenario file (default: the one the recording names)");
  // (Internal: the launcher's reaper, launcher/reaper.h.)
  auto* reap = app.add_subcommand("reap", "")->group("");
  pid_t reap_parent = 0;
  ReaperTask reap_task;
  reap->add_option("--parent", reap_parent)->required();
  reap->add_option("--dir", reap_task.dir)->required();
  reap->add_option("--docker-cleanup", reap_task.docker_cleanup);
  auto* verdict = app.add_subcommand(
      "verdict", "judge a run whose processes someone else started (docker-compose: docker/compose.yaml): waits for "
                 "their status files in DIR/status/, writes DIR/summary.json, exits 0 only if the run is complete");
  verdict->add_option("scenario", scenario_path, "scenario YAML file")->required();
  verdict->add_option("--out", out_dir, "the run's output folder (the processes' --out)")->required();
  bool verdict_no_record = false;
  verdict->add_flag("--no-record", verdict_no_record, "the run has no recorder (no DIR/status/recorder.json to wait for)");
  verdict->add_option("--grace-s", grace_s, "once a process has failed, how long the others may take to write theirs")
      ->check(CLI::Range(0.5, 600.0));
  auto* validate = app.add_subcommand("validate", "check a scenario without running it");
  validate->add_option("scenario", scenario_path, "scenario YAML file")->required();
  CLI11_PARSE(app, argc, argv);

  if (*reap) return RunReaper(reap_parent, reap_task);
  if (*info) return PrintInfo(info_file);
  if (*plot) return PlotFromRecording(plot_dir, plot_scenario);
  if (*console_cmd) {
    const std::string exe = BinDir() + "/satsim-console";
    const std::string port_text = std::to_string(console_file_port), speed_text = fmt::format("{}", console_speed);
    execl(exe.c_str(), exe.c_str(), "--recording", console_file.c_str(), "--port", port_text.c_str(), "--speed",
          speed_text.c_str(), static_cast<char*>(nullptr));
    std::fprintf(stderr, "satsim console: cannot start %s: %s\n", exe.c_str(), std::strerror(errno));
    return 2;
  }
  if (*sec_init) {
    if (sec_init_scenarios.empty()) {
      const fs::path dir = fs::path(SATSIM_SOURCE_DIR) / "scenarios";
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(dir, ec)) {
        if (e.path().extension() == ".yaml") sec_init_scenarios.push_back(e.path().string());
      }
      std::sort(sec_init_scenarios.begin(), sec_init_scenarios.end());
      if (ec || sec_init_scenarios.empty()) {
        std::fprintf(stderr, "satsim security init: no scenario in %s: give --scenario\n", dir.c_str());
        return 2;
      }
    }
    return SecurityInit(sec_init_dir, sec_init_scenarios);
  }
  runtime::Scenario sc;
  try {
    sc = runtime::LoadScenario(scenario_path);
    if (!security_dir.empty()) sc.dds.security_dir = fs::absolute(security_dir).lexically_normal().string();
    nodes::ValidateScenario(sc);
    runtime::EffectiveDomainId(sc);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim: invalid scenario: %s\n", e.what());
    return 2;
  }
  if (*verdict) {
    if (RefuseExternalNodes(sc, "a docker-compose run (its own network)", "docker-compose")) return 2;
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    runtime::InitLogging("satsim:verdict");
    return JudgeRun(sc, out_dir, !verdict_no_record, grace_s, g_signal);
  }
  if (*validate) {
    std::printf("%s: valid (%zu nodes, %zu processes, %.1f s)\n", scenario_path.c_str(), sc.nodes.size(),
                sc.Processes().size(), sc.duration_ns * 1e-9);
    return 0;
  }
  if (!SATSIM_WITH_DDS && !inprocess) {
    std::fprintf(stderr, "satsim: this build has no middleware (configured with -DSATSIM_WITH_DDS=OFF): it runs a "
                         "scenario in one process only; add --inprocess\n");
    return 2;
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
  // External nodes (docs/hardware.md) join over DDS: a run in one process or in containers cannot host them.
  if (inprocess && RefuseExternalNodes(sc, "a run in one process", "--inprocess")) return 2;
  if (docker_mode && RefuseExternalNodes(sc, "a docker run (its own network)", "--docker")) return 2;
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
  int console_port = -1;
  if (console_opt->count() > 0) {
    console_port = 8765;
    if (!console_port_text.empty()) {
      char* end = nullptr;
      const long p = std::strtol(console_port_text.c_str(), &end, 10);
      if (!end || *end || p < 0 || p > 65535) {
        std::fprintf(stderr, "satsim: --console %s: the port must be an integer in 0..65535\n", console_port_text.c_str());
        return 2;
      }
      console_port = static_cast<int>(p);
    }
  }
  try {
    const int rc = inprocess ? RunInProcess(sc, out_dir)
                             : RunDistributed(sc, out_dir, abs_scenario, !no_record, docker_mode, grace_s, console_port);
    if (rc == 0 && !no_plots) MakePlots(sc, out_dir);
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim: %s\n", e.what());
    return 1;
  }
}
