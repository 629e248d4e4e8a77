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
  const rec::RecordingReader db(dir + "/run/record.db");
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
  EXPECT_EQ(r.exit_code, 0) << r.output;   // the run does not depend on its recorder
  const auto s = ReadJson(dir + "/run/summary.json");
  EXPECT_EQ(s["recording"]["complete"], false);
  const rec::RecordingReader db(dir + "/run/record.db");
  uint64_t truth = 0;
  for (const auto& t : db.Topics()) {
    if (t.name == "satsim/plant/truth") truth = db.Stats(t.id).count;
  }
  EXPECT_GT(truth, 100u);   // what was committed before the kill
  EXPECT_LT(truth, 3001u);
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
  // A second recorder on another domain, then the replay into it.
  Launcher second({"--scenario", scenario, "--out", dir + "/again.db"}, 41, dir + "/again.txt", "satsim-record");
  Launcher rep({dir + "/run/record.db", "--fast", "--wait-readers", "1", "--wait-timeout-s", "30"}, 41,
               dir + "/replay.txt", "satsim-replay");
  const Result rr = rep.Wait(120);
  ASSERT_EQ(rr.exit_code, 0) << rr.output;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(second.pid(), SIGTERM);
  const Result sr = second.Wait(60);
  ASSERT_EQ(sr.exit_code, 0) << sr.output;
  const rec::RecordingReader a(dir + "/run/record.db"), b(dir + "/again.db");
  std::map<std::string, int64_t> ids_b;
  for (const auto& t : b.Topics()) ids_b[t.name] = t.id;
  uint64_t compared = 0;
  for (const auto& t : a.Topics()) {
    std::vector<std::vector<uint8_t>> pa, pb;
    a.ForEach(t.id, 0, INT64_MAX, [&](const rec::MessageRow& m) { pa.push_back(m.payload); });
    ASSERT_TRUE(ids_b.count(t.name)) << t.name;
    b.ForEach(ids_b[t.name], 0, INT64_MAX, [&](const rec::MessageRow& m) { pb.push_back(m.payload); });
    EXPECT_EQ(pa.size(), pb.size()) << t.name;
    EXPECT_TRUE(pa == pb) << t.name;
    compared += pa.size();
  }
  // 4 data topics and 3 step-protocol topics, one sample per step (301 steps), plus the READY repeats.
  EXPECT_GE(compared, 7u * 301u - 10u);
}
