// Failures: a killed or hung node is named, the run ends non-zero within the timeout and leaves no
// process behind; a node that hangs at exit is named and killed after the grace period; a stopped
// recorder never gives a "completed" run with a partial recording; a killed launcher leaves neither
// processes nor shared memory; a bad scenario is refused with its line; every socket of a run is on
// loopback.
#include <dirent.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "harness.h"

using namespace satsim::test;

namespace {

std::string LongTumble(const std::string& dir, double timeout_s) {
  return ScenarioVariant("scenarios/tumble.yaml", dir + "/long.yaml", [&](YAML::Node& r) {
    r["scenario"]["duration_s"] = 86400 * 10;
    r["runtime"]["node_timeout_s"] = timeout_s;
  });
}

pid_t FindProcess(const std::string& out_dir, const std::string& exe) {
  for (pid_t p : ProcessesWith("--out " + out_dir)) {
    if (CommandLine(p).find(exe) != std::string::npos) return p;
  }
  return -1;
}

void ExpectNothingLeft(const std::string& out_dir) {
  // The launcher has exited; its children must be gone too.
  for (int i = 0; i < 100 && !ProcessesWith("--out " + out_dir).empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(ProcessesWith("--out " + out_dir).empty()) << "processes left behind";
}

// A long tumble run whose process `exe` gets `sig` at step 200: the run's end, how long after the signal it came,
// and its output folder.
struct Signalled {
  Result result;
  double detect_s = 0;
  std::string out;
};
Signalled SignalAtStep200(const std::string& name, int domain, double timeout_s, const std::string& exe, int sig) {
  const std::string dir = TestDir(name);
  Signalled s;
  s.out = dir + "/run";
  Launcher l({"run", LongTumble(dir, timeout_s), "--out", s.out}, domain, dir + "/run.txt");
  if (!WaitForStep(s.out, 200, 60)) {
    ADD_FAILURE() << ReadFile(dir + "/run.txt");
    return s;
  }
  const pid_t pid = FindProcess(s.out, exe);
  EXPECT_GT(pid, 0) << exe;
  const double t = Now();
  if (pid > 0) kill(pid, sig);
  s.result = l.Wait(60);
  s.detect_s = Now() - t;
  return s;
}

}  // namespace

TEST(Failure, KilledNodeIsNamedAndNothingIsLeftBehind) {
  const Signalled run = SignalAtStep200("kill", 40, 5.0, "satsim-fsw", SIGKILL);
  EXPECT_NE(run.result.exit_code, 0);
  // The launcher sees the child die at once; the bound is the node timeout, doubled, plus 5 s for a loaded
  // machine: a launcher that noticed nothing would wait for the whole 10-day run.
  EXPECT_LT(run.detect_s, 2 * 5.0 + 5.0) << "not detected within the node timeout";
  const auto s = ReadJson(run.out + "/summary.json");
  ASSERT_TRUE(s.is_object()) << run.result.output;
  EXPECT_EQ(s["result"], "failed");
  const std::string error = s["error"];
  EXPECT_NE(error.find("process 'fsw'"), std::string::npos) << error;
  EXPECT_NE(error.find("signal 9"), std::string::npos) << error;
  EXPECT_NE(run.result.output.find("FAILED"), std::string::npos);
  ExpectNothingLeft(run.out);
}

// A process that dies of SIGBUS (what Fast DDS's shared memory does to a process when /dev/shm is full) is named
// with that hint, and the summary says how far the run got, not the scenario's whole duration.
TEST(Failure, ABusErrorPointsAtSharedMemoryAndTheSummarySaysHowFarTheRunGot) {
  const Signalled run = SignalAtStep200("sigbus", 89, 5.0, "satsim-fsw", SIGBUS);
  EXPECT_NE(run.result.exit_code, 0);
  const auto s = ReadJson(run.out + "/summary.json");
  ASSERT_TRUE(s.is_object()) << run.result.output;
  EXPECT_EQ(s["result"], "failed");
  const std::string error = s["error"];
  EXPECT_NE(error.find("process 'fsw'"), std::string::npos) << error;
  EXPECT_NE(error.find("signal 7"), std::string::npos) << error;
  EXPECT_NE(error.find("/dev/shm full?"), std::string::npos) << error;
  const double reached = s["sim_time_s"], duration = s["sim_duration_s"];
  EXPECT_GE(reached, 200.0);   // (tumble's steps are 1 s; the signal came at step 200)
  EXPECT_LT(reached, duration);
  EXPECT_NEAR(s["real_time_factor"].get<double>(), reached / s["wall_s"].get<double>(), 1e-6 * reached);
  EXPECT_NE(run.result.output.find(" s of sim time of " + std::to_string(static_cast<int>(duration)) + ".0 s in "),
            std::string::npos)
      << run.result.output;
  ExpectNothingLeft(run.out);
}

// A /dev/shm too small for the run's DDS participants (a container's default 64 MiB and a fleet, say) is refused
// before any process starts, saying how much there is and how much the run needs; without the check every process
// died of SIGBUS at start-up with no word of why. (A private mount namespace with a 1 MiB /dev/shm: root.)
TEST(Failure, ASharedMemoryTooSmallForTheRunIsRefusedBeforeItStarts) {
  const std::string dir = TestDir("small_shm");
  if (geteuid() != 0 || std::system("unshare -m true 2>/dev/null") != 0) {
    GTEST_SKIP() << "a private mount namespace (unshare -m) cannot be made here: needs root";
  }
  const std::string log = dir + "/run.txt";
  const std::string cmd = "unshare -m sh -c 'mount -t tmpfs -o size=1m tmpfs /dev/shm || exit 99; SATSIM_DOMAIN_ID=90 " +
                          BinDir() + "/satsim run " + SourceDir() + "/scenarios/tumble.yaml --out " + dir +
                          "/run --no-record' > " + log + " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << cmd;
  if (WEXITSTATUS(status) == 99) GTEST_SKIP() << "cannot mount a tmpfs at /dev/shm in a private mount namespace";
  const std::string out = ReadFile(log);
  EXPECT_EQ(WEXITSTATUS(status), 1) << out;
  EXPECT_NE(out.find("/dev/shm has 1.0 MiB free, and the 3 DDS participants of this run need about"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("satsim_profiles.xml"), std::string::npos) << out;   // names the file whose segment_size it is
  EXPECT_EQ(out.find("started satsim-"), std::string::npos) << "a process was started:\n" << out;
  EXPECT_EQ(out.find("Bus error"), std::string::npos) << out;
}

TEST(Failure, HungNodeIsDetectedWithinTheTimeoutAndNamed) {
  const Signalled run = SignalAtStep200("hang", 41, 2.0, "satsim-fsw", SIGSTOP);   // alive but not answering
  EXPECT_NE(run.result.exit_code, 0);
  EXPECT_LT(run.detect_s, 2 * 2.0 + 5.0);   // the node timeout, doubled, plus 5 s for a loaded machine
  const auto s = ReadJson(run.out + "/summary.json");
  ASSERT_TRUE(s.is_object()) << run.result.output;
  const std::string error = s["error"];
  EXPECT_NE(error.find("'fsw'"), std::string::npos) << error;
  EXPECT_NE(error.find("stopped answering"), std::string::npos) << error;
  // The hung producer is blamed, not the nodes blocked waiting for it (the plant's process reports it).
  EXPECT_NE(error.find("node 'fsw' (process fsw) stopped answering"), std::string::npos) << error;
  for (const char* blocked : {"plant", "magnetometer"}) {
    EXPECT_EQ(error.find("node '" + std::string(blocked) + "'"), std::string::npos) << blocked << " blamed: " << error;
  }
  // The launcher continues it (SIGCONT) and stops it (SIGTERM): it ends its run and writes its status.
  EXPECT_EQ(s["nodes"]["fsw"]["status"], "aborted") << s.dump(2);
  ExpectNothingLeft(run.out);
}

// The magnetometer writes no StepDone after its first step (its data imply its steps: docs/runtime.md); hung, it is
// still found within the timeout and named, not the flight software that waits for its data.
TEST(Failure, AHungDeviceWhoseDataImplyItsStepsIsNamedNotItsConsumer) {
  const Signalled run = SignalAtStep200("hang_implied", 88, 2.0, "satsim-devices", SIGSTOP);
  EXPECT_NE(run.result.exit_code, 0);
  EXPECT_LT(run.detect_s, 2 * 2.0 + 5.0);
  const auto s = ReadJson(run.out + "/summary.json");
  ASSERT_TRUE(s.is_object()) << run.result.output;
  const std::string error = s["error"];
  EXPECT_NE(error.find("node 'magnetometer' (process devices) stopped answering"), std::string::npos) << error;
  for (const char* blocked : {"plant", "fsw"}) {
    EXPECT_EQ(error.find("node '" + std::string(blocked) + "'"), std::string::npos) << blocked << " blamed: " << error;
  }
  ExpectNothingLeft(run.out);
}

std::set<std::string> ShmSegments() {
  std::set<std::string> out;
  DIR* d = opendir("/dev/shm");
  while (dirent* e = d ? readdir(d) : nullptr) {
    const std::string n = e->d_name;
    if (n.rfind("fastrtps_", 0) == 0) out.insert(n);
  }
  if (d) closedir(d);
  return out;
}

// A node that hangs while the run ends (stopped, here, after it was lost with on_loss: continue) does
// not keep the launcher waiting: after --grace-s it is named, continued, stopped, and the run fails.
TEST(Failure, NodeHangingAtExitIsNamedAndKilledAfterTheGracePeriod) {
  const std::string dir = TestDir("hang_at_exit");
  const std::string out = dir + "/run";
  const std::string scenario = ScenarioVariant("scenarios/tumble.yaml", dir + "/cont.yaml", [](YAML::Node& r) {
    r["scenario"]["duration_s"] = 20000;
    r["runtime"]["node_timeout_s"] = 3.0;   // long enough that a loaded machine does not lose the others
    NodeNamed(r, "fsw")["on_loss"] = "continue";
  });
  Launcher l({"run", scenario, "--out", out, "--grace-s", "2"}, 46, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(out, 100, 60)) << ReadFile(dir + "/run.txt");
  const pid_t fsw = FindProcess(out, "satsim-fsw");
  ASSERT_GT(fsw, 0);
  kill(fsw, SIGSTOP);
  const Result r = l.Wait(120);
  EXPECT_NE(r.exit_code, 0);
  const auto s = ReadJson(out + "/summary.json");
  ASSERT_TRUE(s.is_object()) << r.output;
  EXPECT_EQ(s["steps"], 20001) << r.output;   // the clock reached the end without it
  EXPECT_EQ(s["result"], "failed");
  const std::string error = s["error"];
  EXPECT_NE(error.find("'fsw' (pid " + std::to_string(fsw) + ") did not exit within 2 s after the clock finished"),
            std::string::npos) << error;
  ExpectNothingLeft(out);
}

// A recorder stopped (SIGSTOP) in the middle of a run: the run either completes with every sample
// recorded or fails saying the recording is incomplete; never "completed" with a partial recording.
TEST(Failure, StoppedRecorderNeverGivesACompletedRunWithAPartialRecording) {
  const std::string dir = TestDir("stopped_recorder");
  const std::string out = dir + "/run";
  const std::string scenario = ScenarioVariant("scenarios/tumble.yaml", dir + "/mid.yaml", [](YAML::Node& r) {
    r["scenario"]["duration_s"] = 20000;
  });
  Launcher l({"run", scenario, "--out", out, "--no-plots"}, 76, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(out, 100, 60)) << ReadFile(dir + "/run.txt");
  const pid_t rec = FindProcess(out + "/record.db", "satsim-record");
  ASSERT_GT(rec, 0);
  kill(rec, SIGSTOP);
  const Result r = l.Wait(300);
  const auto s = ReadJson(out + "/summary.json");
  ASSERT_TRUE(s.is_object()) << r.output;
  if (r.exit_code == 0) {
    EXPECT_EQ(s["recording"]["complete"], true);
    EXPECT_EQ(s["recording"]["lost_samples"], 0);
    // Every step's truth sample is in the recording.
    const Result info = RunSatsim({"info", out + "/record.db"}, 76, dir + "/info.txt");
    ASSERT_EQ(info.exit_code, 0) << info.output;
    std::istringstream lines(info.output);
    std::string line;
    bool seen = false;
    while (std::getline(lines, line)) {
      std::istringstream f(line);
      std::string topic, type, qos;
      uint64_t count = 0;
      if (f >> topic >> type >> qos >> count && topic == "satsim/plant/truth") {
        EXPECT_EQ(count, s["steps"].get<uint64_t>()) << line;
        seen = true;
      }
    }
    EXPECT_TRUE(seen) << info.output;
  } else {
    EXPECT_EQ(s["result"], "failed");
    EXPECT_NE(s["error"].get<std::string>().find("recording"), std::string::npos) << s["error"];
    EXPECT_NE(s["error"].get<std::string>().find("the recorder was stopped"), std::string::npos) << s["error"];
  }
  ExpectNothingLeft(out);
}

// A process whose clock stops (the launcher stopped too, so nobody else ends the run) gives up on its own
// after 2 x node_timeout_s without a StepBegin, names the clock, and exits: no process waits for ever.
TEST(Failure, AProcessWhoseClockStopsGivesUpAfterTwiceTheNodeTimeout) {
  const std::string dir = TestDir("clock_stops");
  const std::string out = dir + "/run";
  Launcher l({"run", LongTumble(dir, 2.0), "--out", out, "--no-record"}, 79, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(out, 200, 60)) << ReadFile(dir + "/run.txt");
  const pid_t plant = FindProcess(out, "satsim-plant"), fsw = FindProcess(out, "satsim-fsw");
  ASSERT_GT(plant, 0);
  ASSERT_GT(fsw, 0);
  kill(l.pid(), SIGSTOP);
  kill(plant, SIGSTOP);
  const double t_stop = Now();
  double gone_after = -1;
  while (Now() - t_stop < 30) {
    if (kill(fsw, 0) != 0 || CommandLine(fsw).empty() || ReadFile("/proc/" + std::to_string(fsw) + "/stat").find(") Z") != std::string::npos) {
      gone_after = Now() - t_stop;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(plant, SIGCONT);
  kill(l.pid(), SIGCONT);
  EXPECT_GT(gone_after, 2 * 2.0 * 0.9) << "gave up before twice the node timeout";
  EXPECT_LT(gone_after, 2 * 2.0 + 10.0) << "did not give up";
  const Result r = l.Wait(60);
  EXPECT_NE(r.exit_code, 0);
  const std::string log = ReadFile(out + "/logs/fsw.log");
  EXPECT_NE(log.find("stopped answering: no step"), std::string::npos) << log;
  ExpectNothingLeft(out);
}

// A launcher killed with SIGKILL: its processes die with it, and its reaper removes the run's
// shared-memory segments (Fast DDS's `fastdds shm clean`) once they are gone.
TEST(Failure, KilledLauncherLeavesNoProcessNorSharedMemory) {
  const std::string dir = TestDir("kill_launcher");
  const std::string out = dir + "/run";
  const auto before = ShmSegments();
  Launcher l({"run", LongTumble(dir, 5.0), "--out", out}, 48, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(out, 200, 60)) << ReadFile(dir + "/run.txt");
  std::set<std::string> of_run;
  for (const auto& seg : ShmSegments()) {
    if (!before.count(seg)) of_run.insert(seg);
  }
  EXPECT_FALSE(of_run.empty()) << "the run made no shared-memory segment: nothing to check";
  kill(l.pid(), SIGKILL);
  l.Wait(10);
  for (int i = 0; i < 600 && !ProcessesWith("--dir " + out).empty(); ++i) {   // the reaper at work
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(ProcessesWith("--dir " + out).empty()) << "the reaper did not finish";
  ExpectNothingLeft(out);
  const auto after = ShmSegments();
  for (const auto& seg : of_run) EXPECT_EQ(after.count(seg), 0u) << "/dev/shm/" << seg << " left behind";
  EXPECT_NE(ReadFile(out + "/logs/reaper.log").find("fastdds shm clean: exit 0"), std::string::npos)
      << ReadFile(out + "/logs/reaper.log");
}

// With on_loss: continue the run goes on without the node; the summary still says it was lost.
TEST(Failure, ContinuePolicyGoesOnWithoutTheNode) {
  const std::string dir = TestDir("continue");
  const std::string out = dir + "/run";
  const std::string scenario = ScenarioVariant("scenarios/tumble.yaml", dir + "/cont.yaml", [](YAML::Node& r) {
    r["scenario"]["duration_s"] = 3000;
    r["runtime"]["node_timeout_s"] = 3.0;
    NodeNamed(r, "fsw")["on_loss"] = "continue";
  });
  Launcher l({"run", scenario, "--out", out}, 75, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(out, 100, 60)) << ReadFile(dir + "/run.txt");
  const pid_t fsw = FindProcess(out, "satsim-fsw");
  ASSERT_GT(fsw, 0);
  kill(fsw, SIGKILL);
  const Result r = l.Wait(120);
  const auto s = ReadJson(out + "/summary.json");
  ASSERT_TRUE(s.is_object()) << r.output;
  EXPECT_EQ(s["steps"], 3001) << r.output;                  // the plant reached the end
  EXPECT_EQ(s["nodes"]["plant"]["status"], "completed");
  EXPECT_EQ(s["nodes"]["magnetometer"]["status"], "completed");
  EXPECT_NE(r.exit_code, 0);                                 // not every node ended cleanly
  // The killed process never sent its tap's final batch: the recording says so, and is not complete.
  EXPECT_EQ(s["recording"]["taps_unfinished"], "fsw") << s["recording"].dump();
  EXPECT_EQ(s["recording"]["complete"], false) << s["recording"].dump();
  ExpectNothingLeft(out);
}

TEST(Failure, SigtermStopsEverythingCleanly) {
  const std::string dir = TestDir("sigterm");
  const std::string out = dir + "/run";
  Launcher l({"run", LongTumble(dir, 5.0), "--out", out}, 43, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(out, 100, 60));
  kill(l.pid(), SIGTERM);
  const Result r = l.Wait(30);
  EXPECT_EQ(r.exit_code, 130);
  const auto s = ReadJson(out + "/summary.json");
  ASSERT_TRUE(s.is_object());
  EXPECT_NE(s["error"].get<std::string>().find("interrupted"), std::string::npos);
  ExpectNothingLeft(out);
}

TEST(Validate, BadScenarioIsRefusedWithItsLineAndNothingRuns) {
  const std::string dir = TestDir("validate");
  const std::string bad = ScenarioVariant("scenarios/tumble.yaml", dir + "/bad.yaml", [](YAML::Node& r) {
    NodeNamed(r, "magnetometer")["rate_hz"] = -1;
  });
  const Result v = RunSatsim({"validate", bad}, 44, dir + "/v.txt");
  EXPECT_EQ(v.exit_code, 2);
  EXPECT_NE(v.output.find("bad.yaml:"), std::string::npos) << v.output;
  EXPECT_NE(v.output.find("nodes.magnetometer.rate_hz = -1 is out of range"), std::string::npos) << v.output;
  const Result run = RunSatsim({"run", bad, "--out", dir + "/run"}, 44, dir + "/r.txt");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_TRUE(ReadJson(dir + "/run/summary.json").is_null());
  const Result good = RunSatsim({"validate", SourceDir() + "/scenarios/tumble.yaml"}, 44, dir + "/g.txt");
  EXPECT_EQ(good.exit_code, 0) << good.output;
}

// During a run no socket of the project's processes is bound to anything but 127.0.0.1.
TEST(Network, EverySocketOfARunIsOnLoopback) {
  const std::string dir = TestDir("sockets");
  const std::string out = dir + "/run";
  Launcher l({"run", LongTumble(dir, 5.0), "--out", out}, 45, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(out, 300, 60));
  std::set<std::string> inodes;
  const auto pids = ProcessesWith("--out " + out);
  ASSERT_GE(pids.size(), 4u);   // launcher + 3 processes
  for (pid_t p : pids) {
    const std::string fd_dir = "/proc/" + std::to_string(p) + "/fd";
    DIR* d = opendir(fd_dir.c_str());
    if (!d) continue;
    while (dirent* e = readdir(d)) {
      char buf[128];
      const ssize_t n = readlink((fd_dir + "/" + e->d_name).c_str(), buf, sizeof buf - 1);
      if (n <= 0) continue;
      buf[n] = 0;
      const std::string link(buf);
      if (link.rfind("socket:[", 0) == 0) inodes.insert(link.substr(8, link.size() - 9));
    }
    closedir(d);
  }
  int udp = 0;
  for (const char* table : {"/proc/net/udp", "/proc/net/tcp", "/proc/net/udp6", "/proc/net/tcp6"}) {
    std::ifstream f(table);
    std::string line;
    std::getline(f, line);
    while (std::getline(f, line)) {
      std::istringstream s(line);
      std::string sl, local, remote, st, q, tm, retr, uid, timeout, inode;
      s >> sl >> local >> remote >> st >> q >> tm >> retr >> uid >> timeout >> inode;
      if (!inodes.count(inode)) continue;
      const std::string t(table);
      EXPECT_TRUE(t.find('6') == std::string::npos) << "IPv6 socket in " << table;
      EXPECT_EQ(local.substr(0, local.find(':')), "0100007F") << table << ": " << line;
      const std::string raddr = remote.substr(0, remote.find(':'));
      EXPECT_TRUE(raddr == "00000000" || raddr == "0100007F") << table << ": " << line;
      if (t == "/proc/net/udp") ++udp;
    }
  }
  EXPECT_GE(udp, 3) << "every participant has UDP sockets on 127.0.0.1";
  kill(l.pid(), SIGTERM);
  l.Wait(30);
  ExpectNothingLeft(out);
}
