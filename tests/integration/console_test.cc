// The live console (docs/console.md) beside real runs: Foxglove clients (tests/console/console_client.py,
// python3-websockets) decode the truth's frames by the advertised IDL alone to the values of truth.csv; two
// more clients subscribed to everything (one too slow to read) change nothing of the run's truth; the run's
// recording plays back and seeks in `satsim console`; headless Chromium shows the page advancing.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "harness.h"

using namespace satsim::test;

namespace {

int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

// A Python client in the background; Wait() gives its exit code (its output in `log`).
class Script : public Background {
 public:
  // (Debian's python3, which has python3-websockets: not a python3 earlier on the PATH.)
  Script(const std::string& script, const std::string& args, const std::string& log)
      : Background("timeout 120 /usr/bin/python3 " + SourceDir() + "/tests/console/" + script + " " + args, log) {}
  int Wait(double timeout_s = 130) { return Background::Wait(timeout_s); }
};

// truth.csv's rows by step: column -> value.
std::map<uint64_t, std::map<std::string, double>> TruthRows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> cols;
  std::stringstream h(line);
  for (std::string c; std::getline(h, c, ',');) cols.push_back(c);
  std::map<uint64_t, std::map<std::string, double>> rows;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::map<std::string, double> row;
    size_t i = 0;
    for (std::string v; std::getline(s, v, ',') && i < cols.size(); ++i) row[cols[i]] = std::strtod(v.c_str(), nullptr);
    rows[static_cast<uint64_t>(row["step"])] = row;
  }
  return rows;
}

// Waits for the console's address line in the run's output; false after `timeout_s`.
bool WaitForConsole(const std::string& log, double timeout_s) {
  const double end = Now() + timeout_s;
  while (Now() < end) {
    if (ReadFile(log).find("[satsim] console: http://127.0.0.1:") != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace

TEST(Console, FoxgloveClientsDecodeTruthByTheAdvertisedIdlAndChangeNothing) {
  const std::string dir = TestDir("console");
  // Two orbits of the safe mode: long enough for the clients to connect and read while it runs.
  const std::string cut = ClosedLoopCut(dir + "/cut.yaml", 12000);
  const int port = FreePort();
  const std::string url = "ws://127.0.0.1:" + std::to_string(port) + "/";
  Launcher run({"run", cut, "--out", dir + "/with", "--no-plots", "--console", std::to_string(port)}, 64,
               dir + "/with.log");
  ASSERT_TRUE(WaitForConsole(dir + "/with.log", 30)) << ReadFile(dir + "/with.log");
  Script decoder("console_client.py", url + " --topic satsim/plant/truth --count 300 --out " + dir + "/frames.jsonl",
                 dir + "/decoder.log");
  Script all("console_client.py", url + " --all --seconds 8", dir + "/all.log");
  Script origin("console_client.py", url + " --foreign-origin", dir + "/origin.log");
  Script slow("console_client.py", url + " --all --stall-s 4 --seconds 8", dir + "/slow.log");
  EXPECT_EQ(decoder.Wait(), 0) << ReadFile(dir + "/decoder.log");
  EXPECT_EQ(all.Wait(), 0) << ReadFile(dir + "/all.log");
  EXPECT_EQ(origin.Wait(), 0) << ReadFile(dir + "/origin.log");
  EXPECT_EQ(slow.Wait(), 0) << ReadFile(dir + "/slow.log");
  const Result r = run.Wait(300);
  ExpectCompleted(r, dir + "/with");
  EXPECT_NE(ReadFile(dir + "/decoder.log").find("every schema parsed"), std::string::npos) << ReadFile(dir + "/decoder.log");

  // Every frame decodes, by the advertised IDL alone, to the row of truth.csv of its step, bit for bit; its
  // timestamp is the scenario's epoch (2026-03-20T12:00:00Z) + its sim time.
  const auto truth = TruthRows(dir + "/with/truth.csv");
  ASSERT_GT(truth.size(), 1000u);
  std::ifstream frames(dir + "/frames.jsonl");
  int checked = 0;
  for (std::string line; std::getline(frames, line);) {
    const auto j = nlohmann::json::parse(line);
    const auto& v = j["values"];
    const uint64_t step = v["header.step"].get<uint64_t>();
    ASSERT_TRUE(truth.count(step)) << "step " << step;
    const auto& row = truth.at(step);
    EXPECT_EQ(v["header.sim_time_ns"].get<int64_t>(), static_cast<int64_t>(row.at("t_ns")));
    EXPECT_EQ(j["timestamp_ns"].get<uint64_t>(), 1774008000000000000ull + v["header.sim_time_ns"].get<uint64_t>());
    const char* names[] = {"p_x", "p_y", "p_z", "v_x", "v_y", "v_z", "q_w", "q_x", "q_y", "q_z", "w_x", "w_y", "w_z"};
    const char* fields[] = {"p_NB_N[0]", "p_NB_N[1]", "p_NB_N[2]", "v_NB_N[0]", "v_NB_N[1]", "v_NB_N[2]", "q_NB[0]",
                            "q_NB[1]",   "q_NB[2]",   "q_NB[3]",   "w_NB_B[0]", "w_NB_B[1]", "w_NB_B[2]"};
    for (int i = 0; i < 13; ++i) EXPECT_EQ(v[fields[i]].get<double>(), row.at(names[i])) << fields[i] << " step " << step;
    ++checked;
  }
  EXPECT_EQ(checked, 300);
  // The clients subscribed to everything got frames, the stalled one too; the console logged its drop count.
  EXPECT_NE(ReadFile(dir + "/all.log").find("message frames"), std::string::npos);
  EXPECT_NE(ReadFile(dir + "/slow.log").find("message frames"), std::string::npos);
  EXPECT_NE(ReadFile(dir + "/with/logs/console.log").find("frames dropped for slow clients"), std::string::npos);

  // The same cut without a console: the same truth, byte for byte.
  const Result bare = RunSatsim({"run", cut, "--out", dir + "/without", "--no-plots"}, 64, dir + "/without.log");
  ExpectCompleted(bare, dir + "/without");
  EXPECT_EQ(ReadFile(dir + "/with/truth.csv"), ReadFile(dir + "/without/truth.csv"));

  // The run's recording in `satsim console`: it plays from the first client on (a Foxglove client gets the
  // truth's frames), pauses, seeks (reset, state and truth at the cursor).
  const int port2 = FreePort();
  Launcher replay({"console", dir + "/with/record.db", std::to_string(port2), "--speed", "2000"}, 64, dir + "/replay.log");
  bool up = false;
  for (int i = 0; i < 200 && !up; ++i) {
    up = ReadFile(dir + "/replay.log").find("http://127.0.0.1:" + std::to_string(port2)) != std::string::npos;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(up) << ReadFile(dir + "/replay.log");
  Script recorded("console_client.py", "ws://127.0.0.1:" + std::to_string(port2) +
                                           "/ --topic satsim/plant/truth --count 20 --out " + dir + "/replayed.jsonl",
                  dir + "/replayed.log");
  EXPECT_EQ(recorded.Wait(), 0) << ReadFile(dir + "/replayed.log");
  Script seek("console_client.py", "ws://127.0.0.1:" + std::to_string(port2) + "/ --page-seek 6000.5", dir + "/seek.log");
  EXPECT_EQ(seek.Wait(), 0) << ReadFile(dir + "/seek.log");
  kill(replay.pid(), SIGTERM);
  const Result rr = replay.Wait(30);
  EXPECT_EQ(rr.exit_code, 0) << rr.output;
}

TEST(Console, APortInUseStopsTheRunBeforeItStartsNamingThePort) {
  const std::string dir = TestDir("console_port");
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(listen(fd, 1), 0);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  const int port = ntohs(a.sin_port);
  const std::string cut = ClosedLoopCut(dir + "/cut.yaml", 100);
  const Result r = RunSatsim({"run", cut, "--out", dir + "/out", "--no-plots", "--console", std::to_string(port)}, 65,
                             dir + "/run.log");
  close(fd);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("cannot listen on 127.0.0.1:" + std::to_string(port)), std::string::npos) << r.output;
  EXPECT_FALSE(std::ifstream(dir + "/out/truth.csv").good()) << "the run started anyway";
  const Result bad = RunSatsim({"run", cut, "--out", dir + "/out2", "--console", "80x"}, 65, dir + "/bad.log");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--console 80x: the port must be an integer in 0..65535"), std::string::npos) << bad.output;
}

TEST(Console, HeadlessChromiumSeesTheLivePageAdvance) {
  const std::string dir = TestDir("console_page");
  const std::string cut = ClosedLoopCut(dir + "/cut.yaml", 12000);
  const int port = FreePort();
  Launcher run({"run", cut, "--out", dir + "/out", "--no-plots", "--console", std::to_string(port)}, 70, dir + "/run.log");
  ASSERT_TRUE(WaitForConsole(dir + "/run.log", 30)) << ReadFile(dir + "/run.log");
  Script page("page_check.py", "http://127.0.0.1:" + std::to_string(port) + "/ --screenshot " + dir + "/page.png --wait 5",
              dir + "/page.log");
  EXPECT_EQ(page.Wait(), 0) << ReadFile(dir + "/page.log");
  ExpectCompleted(run.Wait(300), dir + "/out");
  EXPECT_GT(ReadFile(dir + "/page.png").size(), 10000u);
}

TEST(Console, ThePagesUplinkFormIsAckedThroughTheGroundStation) {
  const std::string dir = TestDir("console_uplink");
  // A year of Molniya with the ground station but no planner of its own: the operator commands.
  const std::string sc = ScenarioVariant("scenarios/molniya_maintenance.yaml", dir + "/molniya.yaml", [](YAML::Node& r) {
    NodeNamed(r, "ground")["planner"] = "none";
    r["scenario"].remove("plots");
  });
  const int port = FreePort();
  Launcher run({"run", sc, "--out", dir + "/out", "--no-plots", "--console", std::to_string(port)}, 71, dir + "/run.log");
  ASSERT_TRUE(WaitForConsole(dir + "/run.log", 30)) << ReadFile(dir + "/run.log");
  // TC_NOOP due in 30 days: the form sends it through the checked path, the FSW ACKs it, the page lists it.
  Script page("page_check.py", "http://127.0.0.1:" + std::to_string(port) + "/ --screenshot " + dir +
                                   "/page.png --wait 2 --uplink 2592000",
              dir + "/page.log");
  EXPECT_EQ(page.Wait(), 0) << ReadFile(dir + "/page.log");
  ExpectCompleted(run.Wait(300), dir + "/out");
  // The FSW executed it: its ACK with executed = true is in the recording's telecommand answers (summary).
  EXPECT_NE(ReadFile(dir + "/out/logs/console.log").find("uplink from the page: #1 NOOP"), std::string::npos);
}

TEST(Console, InASecuredRunOnlyAConsoleWithTheOperatorsIdentityMayUplink) {
  const std::string dir = TestDir("console_secured");
  const std::string sc = ScenarioVariant("scenarios/molniya_maintenance.yaml", dir + "/molniya.yaml", [](YAML::Node& r) {
    NodeNamed(r, "ground")["planner"] = "none";
    r["scenario"].remove("plots");
    // A year in at least 32 s (runtime.max_speed): both consoles' pages see it run (unlimited, a fast machine ran it
    // in 8 s, and the first page had come and gone before the console had authenticated with the run's processes).
    r["runtime"]["max_speed"] = 1000000;
  });
  const std::string secdir = dir + "/sec";
  const Result init = RunSatsim({"security", "init", secdir, "--scenario", sc}, 72, dir + "/init.log");
  ASSERT_EQ(init.exit_code, 0) << init.output;
  const int port = FreePort();
  Launcher run({"run", sc, "--out", dir + "/out", "--no-plots", "--security", secdir, "--run-id", "consolesecured",
                "--console", std::to_string(port)},
               72, dir + "/run.log");
  ASSERT_TRUE(WaitForConsole(dir + "/run.log", 60)) << ReadFile(dir + "/run.log");
  ASSERT_TRUE(WaitForStep(dir + "/out", 1, 60)) << ReadFile(dir + "/run.log");
  // The run's console has the console's identity: it reads everything, and its page says it may not uplink.
  // (A console authenticates with each process before it reads its tap: some seconds in a secured run.)
  Script ro("page_check.py", "http://127.0.0.1:" + std::to_string(port) + "/ --screenshot " + dir +
                                 "/ro.png --wait 4 --expect-no-uplink",
            dir + "/ro.log");
  EXPECT_EQ(ro.Wait(), 0) << ReadFile(dir + "/ro.log");
  // A console started with the operator's identity: its page's telecommand is ACKed.
  const int port2 = FreePort();
  Launcher op({"--scenario", sc, "--identity", secdir + "/operator", "--run-id", "consolesecured", "--port",
               std::to_string(port2)},
              72, dir + "/operator_console.log", "satsim-console");
  bool up = false;
  for (int i = 0; i < 400 && !up; ++i) {
    up = ReadFile(dir + "/operator_console.log").find("http://127.0.0.1:" + std::to_string(port2)) != std::string::npos;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(up) << ReadFile(dir + "/operator_console.log");
  Script page("page_check.py", "http://127.0.0.1:" + std::to_string(port2) + "/ --screenshot " + dir +
                                   "/op.png --wait 4 --uplink 2592000",
              dir + "/op.log");
  EXPECT_EQ(page.Wait(), 0) << ReadFile(dir + "/op.log");
  ExpectCompleted(run.Wait(600), dir + "/out");
  kill(op.pid(), SIGTERM);
  EXPECT_EQ(op.Wait(30).exit_code, 0);
  EXPECT_NE(ReadFile(dir + "/out/logs/console.log").find("this console may not uplink"), std::string::npos);
}
