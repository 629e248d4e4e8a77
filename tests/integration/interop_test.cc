// Other vendors' DDS and external nodes (docs/hardware.md): programs written with Eclipse Cyclone DDS from
// the same IDL (tests/interop/) join satsim runs as external nodes, started outside the launcher.
#include <gtest/gtest.h>
#include <unistd.h>

#include <map>
#include <string>

#include "harness.h"
#include "recording.h"

using namespace satsim::test;
namespace rec = satsim::recorder;

namespace {

// tumble.yaml cut to 600 s, with `edit` applied.
std::string TumbleVariant(const std::string& dir, const std::string& name, const std::function<void(YAML::Node&)>& edit) {
  return ScenarioVariant("scenarios/tumble.yaml", dir + "/" + name + ".yaml", [&](YAML::Node& r) {
    r["scenario"]["duration_s"] = 600;
    edit(r);
  });
}

// The magnetometer of tumble.yaml made perfect (no noise, bias, quantization): the Cyclone driver publishes
// the plant's field as it is, so both runs feed the FSW the same numbers.
void PerfectMagnetometer(YAML::Node& r) {
  YAML::Node m = NodeNamed(r, "magnetometer");
  m.remove("noise_sigma_nT");
  m.remove("bias_nT");
  m.remove("quantization_nT");
}

std::map<std::string, rec::RecordingReader::TopicStats> TopicCounts(const std::string& db_path) {
  const rec::RecordingReader db(db_path);
  std::map<std::string, rec::RecordingReader::TopicStats> out;
  for (const auto& t : db.Topics()) out[t.name] = db.Stats(t.id);
  return out;
}

// The recorded messages of a topic stamped with steps 1.. (a step-done topic also holds READYs and step 0's).
uint64_t StepsAfterZero(const std::string& db_path, const std::string& topic) {
  const rec::RecordingReader db(db_path);
  uint64_t n = 0;
  for (const auto& t : db.Topics()) {
    if (t.name != topic) continue;
    db.ForEach(t.id, 0, INT64_MAX, [&](const rec::MessageRow& m) { n += m.step > 0 ? 1 : 0; });
  }
  return n;
}

std::string RunId(const std::string& what) { return "interop-" + what + "-" + std::to_string(getpid()); }

}  // namespace

// A Cyclone DDS reader of the plant truth, started before the run, declared as an observer node: the run
// waits for it, and it gets every step's sample bit for bit (its file, in truth.csv's format, equals the
// plant's truth.csv byte for byte).
TEST(Interop, ACycloneObserverGetsEveryTruthSampleBitIdentical) {
  const std::string dir = TestDir("interop_observer");
  const std::string run_id = RunId("observer");
  const std::string scenario = TumbleVariant(dir, "observed", [](YAML::Node& r) {
    YAML::Node o;
    o["name"] = "truth_logger";
    o["kind"] = "observer";
    o["external"] = true;
    o["inputs"].push_back("satsim/plant/truth");
    r["nodes"].push_back(o);
  });
  Launcher observer({"--domain", "66", "--run-id", run_id, "--scenario", "tumble", "--process", "truth_logger", "--node",
                     "truth_logger", "--out", dir + "/observer_truth.csv"},
                    66, dir + "/observer.txt", "satsim-cyclone-observer");
  const Result r = RunSatsim({"run", scenario, "--out", dir + "/run", "--run-id", run_id}, 66, dir + "/run.txt");
  const Result o = observer.Wait(120);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("waiting up to"), std::string::npos) << r.output;   // the launcher names what it waits for
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const std::string truth = ReadFile(dir + "/run/truth.csv");
  EXPECT_EQ(std::count(truth.begin(), truth.end(), '\n'), 602);   // the header and steps 0..600
  EXPECT_TRUE(truth == ReadFile(dir + "/observer_truth.csv")) << "the Cyclone observer's rows differ from truth.csv";
  const auto s = ReadJson(dir + "/run/summary.json");
  EXPECT_EQ(s["nodes"]["truth_logger"]["status"], "external");
  // The recorder took the external process's step-dones (no tap carries them): one per step after its READYs.
  EXPECT_EQ(StepsAfterZero(dir + "/run/record.db", "satsim/clock/step_done/truth_logger"), 600u);
}

// The magnetometer of a lockstep run is a Cyclone DDS program: the FSW's results are those of the run with
// the emulated (perfect) magnetometer, exactly, and the recording has the external unit's measurements.
TEST(Interop, ACycloneMagnetometerFeedsTheFswExactlyAsTheEmulator) {
  const std::string dir = TestDir("interop_magnetometer");
  const std::string emulated = TumbleVariant(dir, "emulated", PerfectMagnetometer);
  const Result e = RunSatsim({"run", emulated, "--out", dir + "/emulated"}, 67, dir + "/emulated.txt");
  ExpectCompleted(e, dir + "/emulated");
  const std::string run_id = RunId("magnetometer");
  const std::string external = TumbleVariant(dir, "external", [](YAML::Node& r) {
    PerfectMagnetometer(r);
    YAML::Node m = NodeNamed(r, "magnetometer");
    m["external"] = true;
    m["process"] = "mag_driver";
  });
  Launcher driver({"--domain", "67", "--run-id", run_id, "--scenario", "tumble", "--process", "mag_driver", "--node",
                   "magnetometer", "--rate-hz", "1"},
                  67, dir + "/driver.txt", "satsim-cyclone-magnetometer");
  const Result x = RunSatsim({"run", external, "--out", dir + "/external", "--run-id", run_id}, 67, dir + "/external.txt");
  const Result d = driver.Wait(120);
  ASSERT_EQ(x.exit_code, 0) << x.output;
  ASSERT_EQ(d.exit_code, 0) << d.output;
  EXPECT_NE(d.output.find("601 measurements"), std::string::npos) << d.output;
  const auto se = ReadJson(dir + "/emulated/summary.json");
  const auto sx = ReadJson(dir + "/external/summary.json");
  EXPECT_EQ(sx["metrics"]["fsw_measurements_received"], 601);
  for (const char* m : {"fsw_final_w_perp_degps", "fsw_measurements_received"}) {
    EXPECT_EQ(sx["metrics"][m], se["metrics"][m]) << m;
  }
  EXPECT_GT(se["metrics"]["fsw_final_w_perp_degps"].get<double>(), 0.5);
  const auto counts = TopicCounts(dir + "/external/record.db");
  EXPECT_EQ(counts.at("satsim/dev/magnetometer/meas").count, 601u);
  EXPECT_EQ(StepsAfterZero(dir + "/external/record.db", "satsim/clock/step_done/mag_driver"), 600u);
}

// An external node nobody starts: the run ends at start-up with an error that names it.
TEST(Interop, AMissingExternalNodeIsNamed) {
  const std::string dir = TestDir("interop_missing");
  const std::string scenario = TumbleVariant(dir, "missing", [](YAML::Node& r) {
    r["runtime"]["external_wait_s"] = 3;
    YAML::Node m = NodeNamed(r, "magnetometer");
    m["external"] = true;
    m["process"] = "mag_driver";
  });
  const Result r = RunSatsim({"run", scenario, "--out", dir + "/run"}, 68, dir + "/run.txt");
  EXPECT_NE(r.exit_code, 0);
  const auto s = ReadJson(dir + "/run/summary.json");
  const std::string all = r.output + s.dump();
  EXPECT_NE(all.find("external process 'mag_driver'"), std::string::npos) << all;
  // Neither in one process nor in containers.
  const Result i = RunSatsim({"run", scenario, "--out", dir + "/inprocess", "--inprocess"}, 68, dir + "/inprocess.txt");
  EXPECT_EQ(i.exit_code, 2);
  EXPECT_NE(i.output.find("'magnetometer' are external"), std::string::npos) << i.output;
}

// Paced mode: the Cyclone magnetometer publishes without any step protocol, and the FSW takes its measurements.
TEST(Interop, APacedRunTakesADriverWithoutTheStepProtocol) {
  const std::string dir = TestDir("interop_paced");
  const std::string run_id = RunId("paced");
  const std::string scenario = TumbleVariant(dir, "paced", [](YAML::Node& r) {
    r["scenario"]["duration_s"] = 40;
    r["runtime"]["mode"] = "paced";
    r["runtime"]["pace"] = 10;
    r["runtime"]["paced_step_s"] = 0.5;
    PerfectMagnetometer(r);
    YAML::Node m = NodeNamed(r, "magnetometer");
    m["external"] = true;
    m["process"] = "mag_driver";
  });
  Launcher driver({"--domain", "68", "--run-id", run_id, "--scenario", "tumble", "--process", "mag_driver", "--node",
                   "magnetometer", "--rate-hz", "1", "--paced", "--timeout-s", "5"},
                  68, dir + "/driver.txt", "satsim-cyclone-magnetometer");
  const Result r = RunSatsim({"run", scenario, "--out", dir + "/run", "--run-id", run_id}, 68, dir + "/run.txt");
  const Result d = driver.Wait(120);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(d.exit_code, 0) << d.output;
  const auto s = ReadJson(dir + "/run/summary.json");
  // 41 measurements due (t = 0..40 s); best effort and paced: most of them, not necessarily all.
  EXPECT_GE(s["metrics"]["fsw_measurements_received"].get<int>(), 30) << s.dump(2);
  EXPECT_LE(s["metrics"]["fsw_measurements_received"].get<int>(), 41) << s.dump(2);
}
