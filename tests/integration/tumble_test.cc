// tumble.yaml over real processes: the distributed run equals the in-process run to the bit;
// lookahead changes the delivery order as documented and stays repeatable; paced mode keeps to its pace.
// Where the truth must show the DDS path (concurrent runs, discovery through a server), a closed-loop
// safe-mode cut (harness.h ClosedLoopCut) stands in for the open-loop tumble.
#include <gtest/gtest.h>

#include <set>
#include <thread>

#include "harness.h"

using namespace satsim::test;

TEST(Tumble, DistributedAndInProcessGiveBitIdenticalTruth) {
  const std::string dir = TestDir("identical");
  const std::string scenario = SourceDir() + "/scenarios/tumble.yaml";
  const Result dist = RunSatsim({"run", scenario, "--out", dir + "/dist"}, 30, dir + "/dist.txt");
  ExpectCompleted(dist, dir + "/dist");
  const Result inproc = RunSatsim({"run", scenario, "--out", dir + "/inproc", "--inprocess"}, 30, dir + "/in.txt");
  ExpectCompleted(inproc, dir + "/inproc");

  const std::string truth_d = ReadFile(dir + "/dist/truth.csv");
  const std::string truth_i = ReadFile(dir + "/inproc/truth.csv");
  EXPECT_GT(truth_d.size(), 5940u * 100u);   // one line per step, 5,941 steps
  // (tumble is open loop: equal truth shows the plant's determinism, not the transport; the FSW's figures
  // below do depend on what it received. Closed loops over DDS against one process: SafeModeReference,
  // CmgReference, Tumble.ClosedLoopRunsAtOnceGiveTheTruthTheyGiveAlone.)
  EXPECT_TRUE(truth_d == truth_i) << "truth differs between distributed and in-process runs";

  const auto sd = ReadJson(dir + "/dist/summary.json");
  const auto si = ReadJson(dir + "/inproc/summary.json");
  EXPECT_EQ(sd["mode"], "distributed");
  EXPECT_EQ(si["mode"], "inprocess");
  EXPECT_EQ(sd["steps"], 5941);
  EXPECT_EQ(sd["metrics"], si["metrics"]);   // FSW and device figures too, to the bit
  EXPECT_EQ(sd["metrics"]["fsw_measurements_received"], 5941);
  for (const char* node : {"plant", "magnetometer", "fsw"}) {
    EXPECT_EQ(sd["nodes"][node]["steps"], 5941) << node;
    EXPECT_EQ(sd["nodes"][node]["exit_status"], "exit 0") << node;
  }
  EXPECT_EQ(sd["nodes"]["magnetometer"]["process"], "devices");
  // Every process left its log.
  for (const char* log : {"plant", "devices", "fsw", "launcher"}) {
    EXPECT_FALSE(ReadFile(dir + "/dist/logs/" + std::string(log) + ".log").empty()) << log;
  }
}

// A magnetometer with lookahead: its sample of step k reaches the FSW at step k+1. Both modes agree.
TEST(Tumble, LookaheadDelaysDeliveryByOneStepInBothModes) {
  const std::string dir = TestDir("lookahead");
  const std::string scenario = ScenarioVariant("scenarios/tumble.yaml", dir + "/tumble_la.yaml", [](YAML::Node& r) {
    r["scenario"]["duration_s"] = 600;
    NodeNamed(r, "magnetometer")["lookahead"] = true;
  });
  const Result dist = RunSatsim({"run", scenario, "--out", dir + "/dist"}, 31, dir + "/dist.txt");
  ExpectCompleted(dist, dir + "/dist");
  const Result inproc = RunSatsim({"run", scenario, "--out", dir + "/inproc", "--inprocess"}, 31, dir + "/in.txt");
  ExpectCompleted(inproc, dir + "/inproc");
  const auto sd = ReadJson(dir + "/dist/summary.json");
  const auto si = ReadJson(dir + "/inproc/summary.json");
  EXPECT_EQ(sd["metrics"], si["metrics"]);
  // 601 samples written, the last one after the FSW's last step: 600 consumed.
  EXPECT_EQ(sd["metrics"]["magnetometer_samples"], 601);
  EXPECT_EQ(sd["metrics"]["fsw_measurements_received"], 600);
  EXPECT_TRUE(ReadFile(dir + "/dist/truth.csv") == ReadFile(dir + "/inproc/truth.csv"));
}

// Lookahead in a closed loop: the safe mode's FSW gets the magnetometer a step late, so its dipoles, and the
// plant's truth, differ from the run without lookahead; over DDS and in one process alike, to the bit.
TEST(Tumble, LookaheadInAClosedLoopIsTheSameInBothModes) {
  const std::string dir = TestDir("lookahead_closed_loop");
  const std::string plain = ClosedLoopCut(dir + "/plain.yaml", 3600);
  const std::string late = ClosedLoopCut(dir + "/late.yaml", 3600,
                                         [](YAML::Node& r) { NodeNamed(r, "magnetometer")["lookahead"] = true; });
  const Result d = RunSatsim({"run", late, "--out", dir + "/dist", "--no-record"}, 31, dir + "/dist.txt");
  ExpectCompleted(d, dir + "/dist");
  const Result i = RunSatsim({"run", late, "--out", dir + "/inproc", "--inprocess"}, 31, dir + "/in.txt");
  ExpectCompleted(i, dir + "/inproc");
  const Result p = RunSatsim({"run", plain, "--out", dir + "/plain", "--inprocess"}, 31, dir + "/plain.txt");
  ExpectCompleted(p, dir + "/plain");
  const std::string truth = ReadFile(dir + "/dist/truth.csv");
  EXPECT_TRUE(truth == ReadFile(dir + "/inproc/truth.csv")) << "lookahead differs between the modes";
  EXPECT_FALSE(truth == ReadFile(dir + "/plain/truth.csv")) << "lookahead changed nothing in a closed loop";
  EXPECT_EQ(ReadJson(dir + "/dist/summary.json")["metrics"], ReadJson(dir + "/inproc/summary.json")["metrics"]);
}

// Three closed-loop runs at once (tumble is open loop: its truth would not show a foreign or lost sample):
// a and b on one domain (kept apart by the run partition), c on another, b and c with other attitudes and
// seeds. Each gives the truth it gives alone in one process, and the magnetorquers did act.
TEST(Tumble, ClosedLoopRunsAtOnceGiveTheTruthTheyGiveAlone) {
  const std::string dir = TestDir("domains");
  const std::string a = ClosedLoopCut(dir + "/a.yaml", 3600);
  const std::string b = ClosedLoopCut(dir + "/b.yaml", 3600, [](YAML::Node& r) {
    NodeNamed(r, "plant")["attitude"]["q_SB"] = std::vector<double>{0.5, 0.5, 0.5, 0.5};
    NodeNamed(r, "gnss")["seed"] = 2002;
  });
  const std::string c = ClosedLoopCut(dir + "/c.yaml", 3600, [](YAML::Node& r) {
    NodeNamed(r, "plant")["attitude"]["w_NB_B_degps"] = std::vector<double>{0.05, -0.03, 0.02};
    NodeNamed(r, "magnetometer")["seed"] = 3003;
  });
  Launcher la({"run", a, "--out", dir + "/a", "--no-record"}, 32, dir + "/a.txt");
  Launcher lb({"run", b, "--out", dir + "/b", "--no-record"}, 32, dir + "/b.txt");
  Launcher lc({"run", c, "--out", dir + "/c", "--no-record"}, 33, dir + "/c.txt");
  const Result ra = la.Wait(), rb = lb.Wait(), rc = lc.Wait();
  ExpectCompleted(ra, dir + "/a");
  ExpectCompleted(rb, dir + "/b");
  ExpectCompleted(rc, dir + "/c");
  std::set<std::string> truths;
  for (const auto& [name, scenario] : {std::pair<std::string, std::string>{"a", a}, {"b", b}, {"c", c}}) {
    const Result alone = RunSatsim({"run", scenario, "--out", dir + "/" + name + "_alone", "--inprocess"}, 33,
                                   dir + "/" + name + "_alone.txt");
    ExpectCompleted(alone, dir + "/" + name + "_alone");
    const std::string truth = ReadFile(dir + "/" + name + "/truth.csv");
    EXPECT_TRUE(truth == ReadFile(dir + "/" + name + "_alone/truth.csv")) << name << " differs from its run alone";
    truths.insert(truth);
    const auto m = ReadJson(dir + "/" + name + "/summary.json")["metrics"];
    EXPECT_GT(m["mtb_dipole_impulse_Am2s"].get<double>(), 1000.0) << name << ": the loop was not closed";
    EXPECT_EQ(ReadJson(dir + "/" + name + "/summary.json")["steps"], 3601) << name;
  }
  EXPECT_EQ(truths.size(), 3u) << "the three runs are different spacecraft";
}

// Paced mode: the clock cannot run ahead of pace x wall time.
TEST(Tumble, PacedModeKeepsToItsPace) {
  const std::string dir = TestDir("paced");
  const std::string scenario = ScenarioVariant("scenarios/tumble.yaml", dir + "/paced.yaml", [](YAML::Node& r) {
    r["scenario"]["duration_s"] = 20;
    r["runtime"]["mode"] = "paced";
    r["runtime"]["pace"] = 10.0;
    r["runtime"]["paced_step_s"] = 0.5;
  });
  const Result res = RunSatsim({"run", scenario, "--out", dir + "/run"}, 34, dir + "/run.txt");
  ExpectCompleted(res, dir + "/run");
  const auto s = ReadJson(dir + "/run/summary.json");
  EXPECT_EQ(s["steps"], 41);   // 0 .. 20 s every 0.5 s
  EXPECT_GE(s["loop_wall_s"].get<double>(), 0.9 * 20.0 / 10.0);
  // The 1 Hz magnetometer writes its 21 samples (0..20 s) on its own schedule. Paced nodes run on whatever
  // has arrived, best effort (docs/runtime.md): the FSW gets at most those 21 (the last one, of the last step,
  // lands after the FSW's last step in about half the runs), and under load may miss a few.
  EXPECT_EQ(s["metrics"]["magnetometer_samples"], 21);
  EXPECT_LE(s["metrics"]["fsw_measurements_received"].get<int>(), 21);
  EXPECT_GE(s["metrics"]["fsw_measurements_received"].get<int>(), 15);
}

// The host's step loop on the threads that deliver its samples (the default, docs/runtime.md) and on its own thread
// (SATSIM_RUN_ON_DELIVERY=0): a closed loop over DDS gives the same truth both ways, and the same as in one process;
// each process says which it does.
TEST(Tumble, TheLoopOnTheDeliveringThreadsAndOnItsOwnGiveTheSameTruth) {
  const std::string dir = TestDir("delivery");
  const std::string scenario = ClosedLoopCut(dir + "/delivery.yaml", 3600);
  const Result on_delivery = RunSatsim({"run", scenario, "--out", dir + "/delivery"}, 52, dir + "/delivery.txt");
  ExpectCompleted(on_delivery, dir + "/delivery");
  setenv("SATSIM_RUN_ON_DELIVERY", "0", 1);
  const Result own = RunSatsim({"run", scenario, "--out", dir + "/own"}, 52, dir + "/own.txt");
  unsetenv("SATSIM_RUN_ON_DELIVERY");
  ExpectCompleted(own, dir + "/own");
  const Result inproc = RunSatsim({"run", scenario, "--out", dir + "/inproc", "--inprocess"}, 52, dir + "/in.txt");
  ExpectCompleted(inproc, dir + "/inproc");
  const std::string truth = ReadFile(dir + "/delivery/truth.csv");
  EXPECT_GT(truth.size(), 3600u * 100u);
  EXPECT_TRUE(truth == ReadFile(dir + "/own/truth.csv")) << "the loop on its own thread gave another truth";
  EXPECT_TRUE(truth == ReadFile(dir + "/inproc/truth.csv")) << "the distributed run differs from the one-process run";
  EXPECT_EQ(ReadJson(dir + "/delivery/summary.json")["metrics"], ReadJson(dir + "/own/summary.json")["metrics"]);
  for (const char* log : {"plant", "gnss", "fsw", "mtb", "evaluator"}) {
    const std::string a = ReadFile(dir + "/delivery/logs/" + std::string(log) + ".log");
    const std::string b = ReadFile(dir + "/own/logs/" + std::string(log) + ".log");
    EXPECT_NE(a.find("the step loop runs on the threads that deliver its samples"), std::string::npos) << log;
    EXPECT_NE(b.find("the step loop runs on its own thread"), std::string::npos) << log;
  }
}

// Discovery through a Fast DDS discovery server (started by the launcher on 127.0.0.1): same truth.
TEST(Tumble, DiscoveryServerModeGivesTheSameTruth) {
  const std::string dir = TestDir("server");
  const std::string scenario = ClosedLoopCut(dir + "/server.yaml", 3600, [](YAML::Node& r) {
    r["dds"]["discovery"] = "server";
    r["dds"]["server_port"] = 11960;
  });
  const Result dist = RunSatsim({"run", scenario, "--out", dir + "/dist"}, 36, dir + "/dist.txt");
  ExpectCompleted(dist, dir + "/dist");
  const Result inproc = RunSatsim({"run", scenario, "--out", dir + "/inproc", "--inprocess"}, 36, dir + "/in.txt");
  ExpectCompleted(inproc, dir + "/inproc");
  EXPECT_TRUE(ReadFile(dir + "/dist/truth.csv") == ReadFile(dir + "/inproc/truth.csv"));
  EXPECT_GT(ReadJson(dir + "/dist/summary.json")["metrics"]["mtb_dipole_impulse_Am2s"].get<double>(), 1000.0);
  EXPECT_NE(ReadFile(dir + "/dist/logs/discovery-server.log").find("127.0.0.1]:11960"), std::string::npos);
  EXPECT_TRUE(ProcessesWith(dir + "/dist/dds/discovery_server.xml").empty()) << "discovery server left running";
}
