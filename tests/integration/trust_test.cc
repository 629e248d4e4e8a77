// Runs that cannot be fooled or mixed (issue 17, docs/reliability.md): two runs of one scenario on one
// domain at once each give their solo result; a replay of another run's traffic (its clock topic, its
// RUN_COMPLETE, its measurements) into a running run is refused and counted, and the run completes as if
// alone; a full disk fails the run naming the file.
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <thread>

#include "harness.h"

using namespace satsim::test;
namespace fs = std::filesystem;

namespace {

// Paper 000's safe mode (closed loop: magnetometer -> FSW -> magnetorquers -> plant), half an orbit.
std::string SafeModeCut(const std::string& dir, double duration_s) {
  return ScenarioVariant("scenarios/safe_mode_sso.yaml", dir + "/safe_mode_cut.yaml", [&](YAML::Node& r) {
    r["scenario"]["duration_s"] = duration_s;
    r["scenario"].remove("plots");   // (its paths are relative to the repository's scenarios/)
  });
}


}  // namespace

TEST(Trust, TwoRunsOfOneScenarioOnOneDomainEachGiveTheirSoloResult) {
  const std::string dir = TestDir("trust_two_runs");
  const std::string scenario = SafeModeCut(dir, 2000);
  const Result solo = RunSatsim({"run", scenario, "--out", dir + "/solo", "--no-plots"}, 44, dir + "/solo.txt");
  ExpectCompleted(solo, dir + "/solo");
  // Both on domain 45 at the same time: before run isolation one failed at start-up while its processes ran
  // the other's steps, and the other's FSW took in twice the measurements.
  Launcher a({"run", scenario, "--out", dir + "/a", "--no-plots"}, 45, dir + "/a.txt");
  Launcher b({"run", scenario, "--out", dir + "/b", "--no-plots"}, 45, dir + "/b.txt");
  const Result ra = a.Wait();
  const Result rb = b.Wait();
  ExpectCompleted(ra, dir + "/a");
  ExpectCompleted(rb, dir + "/b");
  const auto s0 = ReadJson(dir + "/solo/summary.json");
  const auto sa = ReadJson(dir + "/a/summary.json");
  const auto sb = ReadJson(dir + "/b/summary.json");
  EXPECT_NE(sa["run_id"], sb["run_id"]);
  EXPECT_EQ(sa["run_id"].get<std::string>().size(), 16u);
  EXPECT_EQ(sa["metrics"], s0["metrics"]);
  EXPECT_EQ(sb["metrics"], s0["metrics"]);
  EXPECT_EQ(sa["metrics"]["fsw_measurements_received"], s0["metrics"]["fsw_measurements_received"]);
  EXPECT_EQ(sa["steps"], s0["steps"]);
  const std::string truth = ReadFile(dir + "/solo/truth.csv");
  EXPECT_GT(truth.size(), 2000u * 100u);
  EXPECT_TRUE(ReadFile(dir + "/a/truth.csv") == truth);
  EXPECT_TRUE(ReadFile(dir + "/b/truth.csv") == truth);
  // Nothing of the other run reached either (their partitions never matched): nothing to refuse.
  EXPECT_FALSE(sa.contains("refused_foreign_samples")) << sa.dump(2);
  EXPECT_FALSE(sb.contains("refused_foreign_samples")) << sb.dump(2);
  // Each recording is of its own run, complete.
  EXPECT_EQ(sa["recording"]["complete"], true);
  EXPECT_EQ(sb["recording"]["complete"], true);
}

// Replays run A's recording (DIR/a: its clock topics, the FSW's StepDones, magnetometer and truth, signed with the same
// node names) as fast as it goes into run B (`b`, writing DIR/b, run id `run_id`), which must then complete with A's
// steps, metrics and truth: its solo result. `wait_readers`: every replay writer first waits for one reader of B.
// Returns B's summary.
static nlohmann::json ReplayIntoAndCompareWithSolo(const std::string& dir, const std::string& run_id, int domain,
                                                   bool wait_readers, Launcher& b) {
  std::vector<std::string> args = {dir + "/a/record.db", "--run-id", run_id, "--fast", "--topics",
                                   "satsim/clock/step_begin,satsim/clock/step_done/fsw,satsim/dev/magnetometer/meas,"
                                   "satsim/plant/truth"};
  if (wait_readers) args.insert(args.end(), {"--wait-readers", "1"});
  Launcher replay(args, domain, dir + "/replay.txt", "satsim-replay");
  const Result rep = replay.Wait(120);
  EXPECT_EQ(rep.exit_code, 0) << rep.output;
  const Result rr = b.Wait();
  ExpectCompleted(rr, dir + "/b");
  const auto sa = ReadJson(dir + "/a/summary.json");
  const auto sb = ReadJson(dir + "/b/summary.json");
  EXPECT_EQ(sb["steps"], sa["steps"]);
  EXPECT_EQ(sb["metrics"], sa["metrics"]);
  EXPECT_TRUE(ReadFile(dir + "/b/truth.csv") == ReadFile(dir + "/a/truth.csv"));
  return sb;
}

// satsim-replay of run A's recording (its step_begin, step_done, its RUN_COMPLETE at the end, its
// measurements signed with the same node names) into run B's partition while B runs.
TEST(Trust, AReplayOfAnotherRunIntoARunningRunIsRefusedAndTheRunCompletesAsAlone) {
  const std::string dir = TestDir("trust_replay");
  // Long enough that the replay (its start-up, discovery and matching take seconds on a busy machine) is
  // still writing while B runs: samples that arrive after B's last step are refused by no one's loop.
  const std::string scenario = SafeModeCut(dir, 6000);
  const Result ra = RunSatsim({"run", scenario, "--out", dir + "/a", "--no-plots"}, 46, dir + "/a.txt");
  ExpectCompleted(ra, dir + "/a");
  // B on the per-topic protocol (SATSIM_FRAMES=0): its processes read the replayed topics, and their writer check is
  // what keeps the replay out. (With frames they do not read those topics at all: the test below.)
  setenv("SATSIM_FRAMES", "0", 1);
  Launcher b({"run", scenario, "--out", dir + "/b", "--no-plots", "--run-id", "trusttestrunb"}, 46, dir + "/b.txt");
  unsetenv("SATSIM_FRAMES");
  ASSERT_TRUE(WaitForStep(dir + "/b", 20, 60)) << ReadFile(dir + "/b.txt");
  // As fast as it goes, into B's partition: it ends long before B. (Each replay writer waits for B's reader of its
  // topic: a write before the match would reach nobody.)
  const auto sb = ReplayIntoAndCompareWithSolo(dir, "trusttestrunb", 46, true, b);
  EXPECT_EQ(sb["run_id"], "trusttestrunb");
  ASSERT_TRUE(sb.contains("refused_foreign_samples")) << sb.dump(2);
  EXPECT_GT(sb["refused_foreign_samples"].get<uint64_t>(), 1000u);
  // The writer is named in the logs, once.
  const std::string fsw_log = ReadFile(dir + "/b/logs/fsw.log");
  EXPECT_NE(fsw_log.find("satsim-replay"), std::string::npos) << fsw_log.substr(0, 3000);
}

// The same replay into a run whose processes exchange frames (docs/runtime.md "Frames", the default): they read no
// topic the replay writes, so nothing of it reaches them (a forged frame is refused: DdsFrames.*), and the run is its
// solo self. The one per-topic stream of a run of frames that a replay can reach: the StepDones of a process whose
// nodes are all implied (Host::DonesApart), which the clock's process reads on their topic; a second replay sends
// the gnss process's, and the clock's process refuses them by their writer.
TEST(Trust, AReplayIntoARunOfFramesChangesNothingAndItsStepDonesAreRefused) {
  const std::string dir = TestDir("trust_replay_frames");
  const std::string scenario = SafeModeCut(dir, 6000);
  const Result ra = RunSatsim({"run", scenario, "--out", dir + "/a", "--no-plots"}, 91, dir + "/a.txt");
  ExpectCompleted(ra, dir + "/a");
  // The clock's process reads the frames whose data or StepDones it needs at every step, not the frames of the
  // sensors, whose nodes are all implied: their rare StepDones come on their own topics.
  const std::string plant_log = ReadFile(dir + "/a/logs/plant.log");
  EXPECT_NE(plant_log.find("frames: reads those of fsw, mtb, sad, evaluator; the StepDones of gnss, magnetometer, mtb, "
                           "sad on their own topics"),
            std::string::npos)
      << plant_log;
  // B held to 300x (20 s; the same truth: Host.AMaxSpeedHoldsTheLoopToItAndChangesNothingElse), so that both replays
  // find it running.
  const std::string held = ScenarioVariant("scenarios/safe_mode_sso.yaml", dir + "/held.yaml", [](YAML::Node& r) {
    r["scenario"]["duration_s"] = 6000;
    r["scenario"].remove("plots");
    r["runtime"]["max_speed"] = 300;
  });
  Launcher b({"run", held, "--out", dir + "/b", "--no-plots", "--run-id", "trusttestframes"}, 91, dir + "/b.txt");
  ASSERT_TRUE(WaitForStep(dir + "/b", 20, 60)) << ReadFile(dir + "/b.txt");
  Launcher dones({dir + "/a/record.db", "--run-id", "trusttestframes", "--fast", "--topics", "satsim/clock/step_done/gnss",
                  "--wait-readers", "1"},
                 91, dir + "/replay_dones.txt", "satsim-replay");
  const auto sb = ReplayIntoAndCompareWithSolo(dir, "trusttestframes", 91, false, b);
  const Result rd = dones.Wait(120);
  EXPECT_EQ(rd.exit_code, 0) << rd.output;
  ASSERT_TRUE(sb.contains("refused_foreign_samples")) << sb.dump(2);
  EXPECT_GE(sb["refused_foreign_samples"].get<uint64_t>(), 1u);
  const std::string b_plant = ReadFile(dir + "/b/logs/plant.log");
  const std::string refusal = "refused a sample on satsim/clock/step_done: a StepDone of node 'gnss' from a tool's participant";
  EXPECT_NE(b_plant.find(refusal), std::string::npos) << b_plant.substr(0, 4000);
  for (const char* p : {"plant", "gnss", "magnetometer", "fsw", "mtb", "sad", "evaluator"}) {
    const std::string log = ReadFile(dir + "/b/logs/" + p + ".log");
    for (size_t at = log.find("refused a sample on "); at != std::string::npos; at = log.find("refused a sample on ", at + 1)) {
      EXPECT_EQ(log.compare(at, refusal.size(), refusal), 0) << p << ": " << log.substr(at, 200);
    }
  }
}

// A full output disk (a 1 MiB tmpfs): the run fails naming the file and the reason, never "completed".
TEST(Trust, AFullDiskFailsTheRunNamingTheFile) {
  const std::string dir = TestDir("trust_disk_full");
  const std::string mnt = dir + "/small";
  fs::create_directories(mnt);
  if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=1m") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs at " << mnt << " (needs root): " << std::strerror(errno);
  }
  struct Unmount {
    std::string m;
    ~Unmount() { umount2(m.c_str(), MNT_DETACH); }
  } unmount{mnt};
  const std::string scenario = SourceDir() + "/scenarios/tumble.yaml";
  // Not recorded: truth.csv (about 1.5 MB) fills the disk.
  const Result r = RunSatsim({"run", scenario, "--out", mnt + "/norec", "--no-record"}, 76, dir + "/norec.txt");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find(": completed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no space left on device: " + mnt + "/norec/truth.csv"), std::string::npos) << r.output;
  umount2(mnt.c_str(), MNT_DETACH);
  ASSERT_EQ(mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=1m"), 0);
  // Recorded: the recording fills it first; the recorder closes its file and says why, and the run fails.
  const Result rec = RunSatsim({"run", scenario, "--out", mnt + "/rec"}, 76, dir + "/rec.txt");
  EXPECT_NE(rec.exit_code, 0) << rec.output;
  EXPECT_EQ(rec.output.find(": completed"), std::string::npos) << rec.output;
  EXPECT_TRUE(rec.output.find("full") != std::string::npos || rec.output.find("no space") != std::string::npos)
      << rec.output;
}
