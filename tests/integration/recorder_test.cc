// The recorder: every topic of a distributed run lands in DIR/record.db with payloads that decode to
// what was sent; SIGKILL of the recorder leaves a readable file and the run goes on; damaged files get
// a clear error from `satsim info`, never a crash.
#include <gtest/gtest.h>
#include <signal.h>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "harness.h"
#include "recording.h"
#include "satsim/runtime/dds_bus.h"
#include "satsim/runtime/message_traits.h"
#include "satsim/runtime/topics.h"
#include "satsimPubSubTypes.h"

using namespace satsim::test;
namespace rec = satsim::recorder;

namespace {
std::string Short(const std::string& dir, double duration_s) {
  return ScenarioVariant("scenarios/tumble.yaml", dir + "/short.yaml",
                         [&](YAML::Node& r) { r["scenario"]["duration_s"] = duration_s; });
}
}  // namespace

TEST(Recorder, RecordsEveryTopicWithPayloadsThatDecodeToTheTruth) {
  const std::string dir = TestDir("recorder");
  const Result r = RunSatsim({"run", Short(dir, 600), "--out", dir + "/run"}, 38, dir + "/run.txt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = ReadJson(dir + "/run/summary.json");
  EXPECT_EQ(s["recording"]["complete"], true);
  EXPECT_EQ(s["recording"]["lost_samples"], 0);
  const rec::RecordingReader db(dir + "/run/record.db");
  // The launcher's recorder of a lockstep run reads the node processes' taps, and every tap's final batch came.
  EXPECT_EQ(db.Meta("readers"), "taps");
  EXPECT_EQ(s["recording"]["readers"], "taps");
  EXPECT_EQ(db.Meta("lost_samples"), "0");
  EXPECT_EQ(db.Meta("taps_unfinished"), "");
  EXPECT_TRUE(db.indexed());   // built when the recorder closed the file
  std::map<std::string, rec::TopicRow> topics;
  for (const auto& t : db.Topics()) topics[t.name] = t;
  for (const char* t : {"satsim/plant/truth", "satsim/plant/environment", "satsim/dev/magnetometer/meas",
                        "satsim/fsw/status"}) {
    ASSERT_TRUE(topics.count(t)) << t;
    EXPECT_EQ(db.Stats(topics[t].id).count, 601u) << t;   // one per step, steps 0..600
    EXPECT_NE(topics[t].type_description.find("struct "), std::string::npos) << t;
  }
  EXPECT_NE(db.Meta("idl").find("module satsim"), std::string::npos);
  // The truth payloads decode to the plant's truth.csv, to the bit.
  std::ifstream csv(dir + "/run/truth.csv");
  std::string line;
  std::getline(csv, line);   // header
  satsim::msg::PlantTruthPubSubType type;
  int rows = 0;
  db.ForEach(topics["satsim/plant/truth"].id, 0, INT64_MAX, [&](const rec::MessageRow& m) {
    eprosima::fastrtps::rtps::SerializedPayload_t p(static_cast<uint32_t>(m.payload.size()));
    std::memcpy(p.data, m.payload.data(), m.payload.size());
    p.length = static_cast<uint32_t>(m.payload.size());
    satsim::msg::PlantTruth t;
    ASSERT_TRUE(type.deserialize(&p, &t));
    ASSERT_TRUE(std::getline(csv, line));
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    EXPECT_EQ(std::stoll(cells[1]), m.sim_time_ns);
    EXPECT_EQ(std::stod(cells[2]), t.p_NB_N()[0]);
    EXPECT_EQ(std::stod(cells[8]), t.q_NB()[0]);
    EXPECT_EQ(m.sim_time_ns, t.header().sim_time_ns());
    ++rows;
  });
  EXPECT_EQ(rows, 601);
  // satsim info reads it.
  const Result info = RunSatsim({"info", dir + "/run/record.db"}, 38, dir + "/info.txt");
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("satsim/plant/truth"), std::string::npos);
}

TEST(Recorder, SigkillLeavesAReadableFileAndTheRunGoesOn) {
  const std::string dir = TestDir("recorder_kill");
  Launcher l({"run", Short(dir, 3000), "--out", dir + "/run"}, 39, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(dir + "/run", 500, 60));
  bool killed = false;
  for (pid_t p : ProcessesWith(dir + "/run/record.db")) {
    if (CommandLine(p).find("satsim-record") != std::string::npos) killed = ::kill(p, SIGKILL) == 0;
  }
  ASSERT_TRUE(killed);
  const Result r = l.Wait(300);
  // The run does not depend on its recorder: every node goes on to the end. But a run whose recording is
  // incomplete did not complete (issue 17): the verdict is non-zero and names the recorder.
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const auto s = ReadJson(dir + "/run/summary.json");
  EXPECT_EQ(s["recording"]["complete"], false);
  EXPECT_EQ(s["result"], "failed");
  EXPECT_NE(s["error"].get<std::string>().find("the recording is incomplete: satsim-record ended with signal 9"),
            std::string::npos) << s.dump(2);
  for (auto& [name, n] : s["nodes"].items()) {
    EXPECT_EQ(n["status"], "completed") << name;
    EXPECT_EQ(n["steps"], 3001) << name;
  }
  const rec::RecordingReader db(dir + "/run/record.db");
  EXPECT_FALSE(db.indexed());   // the index is built on close: a killed recorder leaves none
  uint64_t truth = 0;
  int64_t truth_id = 0;
  for (const auto& t : db.Topics()) {
    if (t.name == "satsim/plant/truth") {
      truth = db.Stats(t.id).count;
      truth_id = t.id;
    }
  }
  EXPECT_GT(truth, 100u);   // what was committed before the kill
  EXPECT_LT(truth, 3001u);
  // Read without the index: still every row, in sim-time order, one per step.
  uint64_t rows = 0;
  int64_t previous_ns = -1;
  db.ForEach(truth_id, 0, INT64_MAX, [&](const rec::MessageRow& m) {
    EXPECT_GT(m.sim_time_ns, previous_ns);
    previous_ns = m.sim_time_ns;
    ++rows;
  });
  EXPECT_EQ(rows, truth);
  const Result info = RunSatsim({"info", dir + "/run/record.db"}, 39, dir + "/info.txt");
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("no index"), std::string::npos) << info.output;
}

TEST(Recorder, DamagedFilesGetAClearError) {
  const std::string dir = TestDir("recorder_damaged");
  std::ofstream(dir + "/garbage.db") << "this is not a database, just text that is long enough to be read";
  Result r = RunSatsim({"info", dir + "/garbage.db"}, 38, dir + "/g.txt");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("garbage.db"), std::string::npos) << r.output;
  r = RunSatsim({"info", dir + "/missing.db"}, 38, dir + "/m.txt");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("no such recording"), std::string::npos) << r.output;
  // A real recording cut in half.
  {
    rec::RecordingWriter w(dir + "/full.db");
    w.SetMeta("scenario", "x");
    const int64_t id = w.AddTopic({0, "t", "satsim::msg::PlantTruth", "", "data"});
    rec::MessageRow m;
    m.topic_id = id;
    m.payload.assign(4000, 7);
    for (int i = 0; i < 200; ++i) w.Add(m);
  }
  const auto size = std::filesystem::file_size(dir + "/full.db");
  std::filesystem::copy_file(dir + "/full.db", dir + "/cut.db");
  std::filesystem::resize_file(dir + "/cut.db", size / 2);
  r = RunSatsim({"info", dir + "/cut.db"}, 38, dir + "/c.txt");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cut.db"), std::string::npos) << r.output;
}

// Record -> replay -> record again: every topic's payloads identical, in order.
TEST(Recorder, ReplayIsRecordedAgainByteForByte) {
  const std::string dir = TestDir("replay");
  const std::string scenario = Short(dir, 300);
  const Result r = RunSatsim({"run", scenario, "--out", dir + "/run"}, 40, dir + "/run.txt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // A second recorder on another domain, then the replay into it: both of one run (its partition).
  Launcher second({"--scenario", scenario, "--out", dir + "/again.db", "--run-id", "again"}, 41, dir + "/again.txt",
                  "satsim-record");
  Launcher rep({dir + "/run/record.db", "--fast", "--wait-readers", "1", "--wait-timeout-s", "30", "--run-id", "again"},
               41, dir + "/replay.txt", "satsim-replay");
  const Result rr = rep.Wait(120);
  ASSERT_EQ(rr.exit_code, 0) << rr.output;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(second.pid(), SIGTERM);
  const Result sr = second.Wait(60);
  ASSERT_EQ(sr.exit_code, 0) << sr.output;
  const rec::RecordingReader a(dir + "/run/record.db"), b(dir + "/again.db");
  std::map<std::string, int64_t> ids_b;
  for (const auto& t : b.Topics()) ids_b[t.name] = t.id;
  uint64_t compared = 0, magnetometer_dones = 0;
  for (const auto& t : a.Topics()) {
    std::vector<std::vector<uint8_t>> pa, pb;
    a.ForEach(t.id, 0, INT64_MAX, [&](const rec::MessageRow& m) { pa.push_back(m.payload); });
    ASSERT_TRUE(ids_b.count(t.name)) << t.name;
    b.ForEach(ids_b[t.name], 0, INT64_MAX, [&](const rec::MessageRow& m) { pb.push_back(m.payload); });
    EXPECT_EQ(pa.size(), pb.size()) << t.name;
    EXPECT_TRUE(pa == pb) << t.name;
    compared += pa.size();
    if (t.name == "satsim/clock/step_done/devices") magnetometer_dones = pa.size();
  }
  // 4 data topics and 2 step-protocol topics (step_begin, the FSW's step_done), one sample per step (301 steps), plus
  // the READY repeats and the magnetometer's few StepDones (its data imply its steps: docs/runtime.md).
  EXPECT_GE(compared, 6u * 301u - 10u);
  // The magnetometer's process (devices): its READYs, its first step's and a liveness one every 250 ms of a ~1 s loop,
  // far fewer than its 301 steps.
  EXPECT_GE(magnetometer_dones, 1u);
  EXPECT_LT(magnetometer_dones, 100u);
}

namespace {
std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream f(path);
  for (std::string line; std::getline(f, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

std::map<uint64_t, std::vector<uint8_t>> PayloadsByStep(const std::string& db_path, const std::string& topic) {
  const rec::RecordingReader db(db_path);
  std::map<uint64_t, std::vector<uint8_t>> out;
  for (const auto& t : db.Topics()) {
    if (t.name != topic) continue;
    db.ForEach(t.id, INT64_MIN, INT64_MAX, [&](const rec::MessageRow& m) { out[m.step] = m.payload; });
  }
  return out;
}
}  // namespace

// satsim-export: the truth topic as CSV equals the plant's own truth.csv, field by field, with units.
TEST(Export, TruthTopicAsCsvWithOneColumnPerField) {
  const std::string dir = TestDir("export");
  const Result r = RunSatsim({"run", Short(dir, 60), "--out", dir + "/run"}, 46, dir + "/run.txt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Launcher ex({dir + "/run/record.db", "--topic", "satsim/plant/truth", "--csv", dir + "/truth_export.csv"}, 46,
              dir + "/export.txt", "satsim-export");
  const Result e = ex.Wait(60);
  ASSERT_EQ(e.exit_code, 0) << e.output;
  const auto exported = ReadCsv(dir + "/truth_export.csv");
  const auto plant = ReadCsv(dir + "/run/truth.csv");
  ASSERT_EQ(exported.size(), 62u);   // header + steps 0..60
  ASSERT_EQ(plant.size(), exported.size());
  const auto& head = exported[0];
  auto col = [&](const std::string& name) {
    auto it = std::find(head.begin(), head.end(), name);
    EXPECT_NE(it, head.end()) << name;
    return static_cast<size_t>(it - head.begin());
  };
  const size_t t = col("header.sim_time_ns [ns]"), x = col("p_NB_N[0] [m]"), q0 = col("q_NB[0]");
  col("w_NB_B[2] [rad/s]");
  col("header.source_node");
  for (size_t i = 1; i < exported.size(); ++i) {
    EXPECT_EQ(exported[i][t], plant[i][1]);
    EXPECT_EQ(std::stod(exported[i][x]), std::stod(plant[i][2]));
    EXPECT_EQ(std::stod(exported[i][q0]), std::stod(plant[i][8]));
  }
  // An unknown topic names the known ones; a damaged file is an error, not a crash.
  Launcher bad({dir + "/run/record.db", "--topic", "satsim/no/such", "--csv", dir + "/x.csv"}, 46, dir + "/bad.txt",
               "satsim-export");
  const Result b = bad.Wait(60);
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.output.find("satsim/plant/truth"), std::string::npos) << b.output;
  std::ofstream(dir + "/junk.db") << "not a database";
  Launcher junk({dir + "/junk.db", "--list"}, 46, dir + "/junk.txt", "satsim-export");
  EXPECT_EQ(junk.Wait(60).exit_code, 2);
}

// Lockstep replay standing in for nodes: the recorded plant and magnetometer drive a live FSW process
// over DDS, and the FSW writes exactly what it wrote in the recorded run.
TEST(Replay, StandsInForThePlantAndSensorOfALiveLockstepFsw) {
  const std::string dir = TestDir("replay_node");
  const Result r = RunSatsim({"run", Short(dir, 300), "--out", dir + "/run"}, 76, dir + "/run.txt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto replace_plant = [&](YAML::Node& root) {
        root["scenario"]["duration_s"] = 300;
        YAML::Node fsw = NodeNamed(root, "fsw");
        YAML::Node replay;
        replay["name"] = "replay";
        replay["kind"] = "replay";
        replay["file"] = dir + "/run/record.db";
        replay["nodes"].push_back("plant");
        replay["nodes"].push_back("magnetometer");
        YAML::Node nodes;
        nodes.push_back(replay);
        nodes.push_back(fsw);
        root["nodes"] = nodes;
  };
  const std::string replay_scenario = ScenarioVariant("scenarios/tumble.yaml", dir + "/replay.yaml", replace_plant);
  const Result r2 = RunSatsim({"run", replay_scenario, "--out", dir + "/replayed"}, 76, dir + "/replayed.txt");
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  const auto s2 = ReadJson(dir + "/replayed/summary.json");
  EXPECT_EQ(s2["nodes"]["fsw"]["process"], "fsw");
  EXPECT_EQ(s2["nodes"]["replay"]["status"], "completed");
  const auto original = PayloadsByStep(dir + "/run/record.db", "satsim/fsw/status");
  const auto replayed = PayloadsByStep(dir + "/replayed/record.db", "satsim/fsw/status");
  ASSERT_EQ(original.size(), 301u);
  ASSERT_EQ(replayed.size(), original.size());
  int equal = 0;
  for (const auto& [step, payload] : original) equal += replayed.count(step) && replayed.at(step) == payload;
  EXPECT_EQ(equal, 301);
  // A replay node that names a node the recording does not have is refused before anything starts.
  const std::string wrong = ScenarioVariant("scenarios/tumble.yaml", dir + "/wrong.yaml", [&](YAML::Node& root) {
    replace_plant(root);
    root["nodes"][0]["nodes"].push_back("gyro");
  });
  const Result w = RunSatsim({"validate", wrong}, 76, dir + "/wrong.txt");
  EXPECT_EQ(w.exit_code, 2);
  EXPECT_NE(w.output.find("'gyro', which wrote nothing"), std::string::npos) << w.output;
}

// satsim plot DIR: the evaluator runs again from the recording and gets the run's metrics; the figures
// are drawn.
TEST(Plot, FiguresAndMetricsFromTheRecording) {
  const std::string dir = TestDir("plot");
  const Result r = RunSatsim({"run", SourceDir() + "/scenarios/cmg_roll30.yaml", "--out", dir + "/run", "--no-plots"},
                             48, dir + "/run.txt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv_of_run = ReadFile(dir + "/run/cmg_slew.csv");
  std::filesystem::remove(dir + "/run/cmg_slew.csv");
  ASSERT_FALSE(std::filesystem::exists(dir + "/run/plots"));
  const Result p = RunSatsim({"plot", dir + "/run"}, 48, dir + "/plot.txt");
  ASSERT_EQ(p.exit_code, 0) << p.output;
  EXPECT_NE(p.output.find("metrics: "), std::string::npos) << p.output;
  const auto pos = p.output.find("metrics: ");
  const std::string counts = p.output.substr(pos + 9, p.output.find(" equal", pos) - pos - 9);   // "N of M"
  const int n = std::stoi(counts), m = std::stoi(counts.substr(counts.find("of ") + 3));
  EXPECT_GE(m, 4) << p.output;
  EXPECT_EQ(n, m) << p.output;
  EXPECT_EQ(ReadFile(dir + "/run/cmg_slew.csv"), csv_of_run);
  int pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/run/plots")) pngs += e.path().extension() == ".png";
  EXPECT_GE(pngs, 4);
}

// A best-effort recorder (standalone satsim-record --best-effort) counts what it misses from the gaps in the
// writer's sequence numbers. Stopped (SIGSTOP) while a writer goes as fast as it can, it misses samples; a
// last sample after it is continued closes the tail, so every loss is a gap: recorded + lost_samples is
// exactly what was written, and lost_samples > 0.
TEST(Recorder, ABestEffortRecordersLossesAreCountedExactly) {
  const std::string dir = TestDir("best_effort_loss");
  Launcher recorder({"--scenario", SourceDir() + "/scenarios/tumble.yaml", "--out", dir + "/record.db", "--best-effort"},
                    80, dir + "/record.txt", "satsim-record");
  satsim::runtime::DdsOptions opt;
  opt.domain_id = 80;   // the Launcher gives the recorder this domain
  opt.participant_name = "loss-writer";
  satsim::runtime::DdsBus bus(opt);
  auto writer = bus.CreateWriter(satsim::topics::kMagnetometerMeas,
                                 satsim::runtime::MessageTraits<satsim::msg::MagnetometerMeasurement>::Ops(),
                                 satsim::runtime::QosKind::kData);
  for (int i = 0; i < 1500 && writer->matched() < 1; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_GE(writer->matched(), 1u) << ReadFile(dir + "/record.txt");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  satsim::msg::MagnetometerMeasurement m;
  m.spacecraft_id(1);
  m.header().source_node("magnetometer");
  m.valid(true);
  uint64_t sent = 0;
  auto write = [&](int n) {
    for (int i = 0; i < n; ++i, ++sent) {
      m.header().step(sent);
      m.header().sim_time_ns(static_cast<int64_t>(sent) * 1000);
      writer->Write(&m);
    }
  };
  write(1000);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(recorder.pid(), SIGSTOP);
  write(100000);
  kill(recorder.pid(), SIGCONT);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  write(1);   // after the recorder caught up: the samples it missed before are a gap
  std::this_thread::sleep_for(std::chrono::seconds(1));
  kill(recorder.pid(), SIGTERM);
  const Result r = recorder.Wait(60);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const rec::RecordingReader db(dir + "/record.db");
  EXPECT_EQ(db.Meta("readers"), "best_effort");
  uint64_t recorded = 0;
  for (const auto& t : db.Topics()) {
    if (t.name == satsim::topics::kMagnetometerMeas) db.ForEach(t.id, INT64_MIN, INT64_MAX, [&](const rec::MessageRow&) { ++recorded; });
  }
  const uint64_t lost = std::stoull(db.Meta("lost_samples"));
  EXPECT_GT(lost, 0u) << "the stopped recorder missed nothing: nothing was checked";
  EXPECT_LT(recorded, sent);
  EXPECT_EQ(recorded + lost, sent) << recorded << " recorded, " << lost << " counted lost, " << sent << " written";
}
