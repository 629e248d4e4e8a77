// DDS Security (issue 19, docs/security.md) on real runs: a secured run gives the unsecured truth, byte for
// byte; a participant without an identity matches none of its endpoints and the run completes undisturbed;
// only the operator's uplink is executed (the observer's, an unauthenticated one and another CA's are not,
// and each uplink exits non-zero); a tampered permissions file stops its process at start-up, named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "harness.h"
#include "recording.h"

using namespace satsim::test;
namespace fs = std::filesystem;

namespace {

std::string SafeModeCut(const std::string& dir, double duration_s, const std::string& security_dir = "") {
  return ScenarioVariant("scenarios/safe_mode_sso.yaml", dir + "/safe_mode_cut.yaml", [&](YAML::Node& r) {
    r["scenario"]["duration_s"] = duration_s;
    r["scenario"].remove("plots");   // (its paths are relative to the repository's scenarios/)
    if (!security_dir.empty()) r["dds"]["security_dir"] = security_dir;
  });
}

void SecurityInit(const std::string& secdir, const std::vector<std::string>& scenarios, int domain, const std::string& log) {
  std::vector<std::string> args = {"security", "init", secdir};
  for (const auto& s : scenarios) {
    args.push_back("--scenario");
    args.push_back(s);
  }
  const Result r = RunSatsim(args, domain, log);
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

// Every file under `dir` (logs, CSVs, summary, recording): none holds a private key or a line of one.
void ExpectNoKeyIn(const std::string& dir, const std::string& key_pem) {
  std::vector<std::string> key_lines;
  std::istringstream k(key_pem);
  for (std::string line; std::getline(k, line);) {
    if (line.size() > 20 && line.find("-----") == std::string::npos) key_lines.push_back(line);
  }
  ASSERT_FALSE(key_lines.empty());
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string text = ReadFile(e.path().string());
    EXPECT_EQ(text.find("PRIVATE KEY"), std::string::npos) << e.path();
    for (const auto& l : key_lines) EXPECT_EQ(text.find(l), std::string::npos) << "a line of a private key in " << e.path();
  }
}

}  // namespace

TEST(Security, SecuredRunsGiveTheUnsecuredTruthAndRecordWhoTookPart) {
  const std::string dir = TestDir("security_truth");
  const std::string secdir = dir + "/sec";
  const std::string cut = SafeModeCut(dir, 1500);
  const std::string tumble = SourceDir() + "/scenarios/tumble.yaml";
  SecurityInit(secdir, {cut, tumble}, 60, dir + "/init.txt");
  for (const auto& [name, scenario] : {std::pair<std::string, std::string>{"tumble", tumble}, {"cut", cut}}) {
    SCOPED_TRACE(name);
    const std::string plain = dir + "/" + name + "_plain", secured = dir + "/" + name + "_secured";
    ExpectCompleted(RunSatsim({"run", scenario, "--out", plain, "--no-plots"}, 60, plain + ".txt"), plain);
    const Result r = RunSatsim({"run", scenario, "--out", secured, "--no-plots", "--security", secdir}, 60, secured + ".txt");
    ExpectCompleted(r, secured);
    EXPECT_NE(r.output.find("secured run"), std::string::npos) << r.output;
    const std::string truth = ReadFile(plain + "/truth.csv");
    EXPECT_GT(truth.size(), 1000u * 100u);
    EXPECT_TRUE(ReadFile(secured + "/truth.csv") == truth) << "the secured truth differs";
    // The summary and the recording say it was secured, and by whom.
    const auto s = ReadJson(secured + "/summary.json");
    EXPECT_EQ(s["security"]["secured"], true) << s.dump(2);
    EXPECT_EQ(s["security"]["identities"]["plant"], "CN=plant,O=satsim") << s.dump(2);
    EXPECT_EQ(ReadJson(plain + "/summary.json")["security"]["secured"], false);
    EXPECT_EQ(s["recording"]["complete"], true) << s.dump(2);
    const satsim::recorder::RecordingReader rec(secured + "/record.db");
    EXPECT_EQ(rec.Meta("security"), "secured");
    const std::string ids = rec.Meta("security_identities");
    EXPECT_NE(ids.find("CN=recorder,O=satsim"), std::string::npos) << ids;
    EXPECT_NE(ids.find("CN=plant,O=satsim"), std::string::npos) << ids;
    EXPECT_EQ(satsim::recorder::RecordingReader(plain + "/record.db").Meta("security"), "unsecured");
    ExpectNoKeyIn(secured, ReadFile(secdir + "/plant/key.pem"));
    ExpectNoKeyIn(secured, ReadFile(secdir + "/ca/identity_ca.key"));
  }
}

TEST(Security, AParticipantWithoutIdentityMatchesNothingAndTheRunCompletesUndisturbed) {
  const std::string dir = TestDir("security_intruder");
  const std::string secdir = dir + "/sec";
  // An unsecured run of the cut: its recording is what the intruder replays.
  const std::string short_cut = SafeModeCut(dir, 1500);
  ExpectCompleted(RunSatsim({"run", short_cut, "--out", dir + "/a", "--no-plots"}, 61, dir + "/a.txt"), dir + "/a");
  const std::string cut = SafeModeCut(dir, 6000, "sec");   // (dds.security_dir, relative to the scenario)
  SecurityInit(secdir, {cut}, 61, dir + "/init.txt");
  const Result solo = RunSatsim({"run", cut, "--out", dir + "/solo", "--no-plots"}, 61, dir + "/solo.txt");
  ExpectCompleted(solo, dir + "/solo");
  Launcher b({"run", cut, "--out", dir + "/b", "--no-plots", "--run-id", "securityrunb"}, 61, dir + "/b.txt");
  ASSERT_TRUE(WaitForStep(dir + "/b", 20, 60)) << ReadFile(dir + "/b.txt");
  // Run A's clock, completion and measurements into B's partition, without an identity: on an unsecured
  // run these reach every reader (and are refused by the step protocol, Trust.*); here no reader matches.
  Launcher replay({dir + "/a/record.db", "--run-id", "securityrunb", "--fast", "--wait-readers", "1", "--wait-timeout-s",
                   "10", "--topics", "satsim/clock/step_begin,satsim/dev/magnetometer/meas"},
                  61, dir + "/replay.txt", "satsim-replay");
  const Result rep = replay.Wait(120);
  EXPECT_NE(rep.exit_code, 0) << rep.output;
  EXPECT_NE(rep.output.find("reader(s) on"), std::string::npos) << rep.output;
  const Result rb = b.Wait();
  ExpectCompleted(rb, dir + "/b");
  const auto sb = ReadJson(dir + "/b/summary.json");
  EXPECT_EQ(sb["security"]["secured"], true);
  EXPECT_FALSE(sb.contains("refused_foreign_samples")) << "an unauthenticated sample reached the run: " << sb.dump(2);
  EXPECT_EQ(sb["metrics"], ReadJson(dir + "/solo/summary.json")["metrics"]);
  EXPECT_TRUE(ReadFile(dir + "/b/truth.csv") == ReadFile(dir + "/solo/truth.csv"));
}

TEST(Security, OnlyTheOperatorsUplinkIsExecuted) {
  const std::string dir = TestDir("security_uplink");
  const std::string scenario = ScenarioVariant("scenarios/molniya_maintenance.yaml", dir + "/scenario.yaml", [](YAML::Node& root) {
    NodeNamed(root, "ground")["planner"] = "none";
    NodeNamed(root, "evaluator")["compare_with_library"] = false;
    NodeNamed(root, "plant")["max_step_s"] = 600;
    // A year at most 300,000 times real time (runtime.max_speed): at least 105 s, so that the run outlasts the five
    // uplinks below (~35 s; without the limit a fast machine ran it in 23 s and the last ones found it over).
    root["runtime"]["max_speed"] = 300000;
    root["scenario"]["plots"] = YAML::Node(YAML::NodeType::Sequence);
  });
  const std::string secdir = dir + "/sec", other = dir + "/other_ca";
  SecurityInit(secdir, {scenario}, 62, dir + "/init.txt");
  SecurityInit(other, {scenario}, 62, dir + "/init_other.txt");
  Launcher p({"plan", scenario, "--from", "15552000", "--to", "31000000", "--first-sequence", "100", "--out",
              dir + "/plan.json"},
             62, dir + "/plan.txt", "satsim-ground");
  ASSERT_EQ(p.Wait(120).exit_code, 0);
  const auto plan = ReadJson(dir + "/plan.json");
  const size_t n = plan["telecommands"].size();
  ASSERT_GE(n, 3u);
  Launcher run({"run", scenario, "--no-record", "--out", dir + "/run", "--security", secdir, "--run-id", "securityuplink"},
               62, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(dir + "/run", 1, 60)) << ReadFile(dir + "/run.txt");
  const Result op = Launcher({"uplink", dir + "/plan.json", "--timeout-s", "60", "--identity", secdir + "/operator"}, 62,
                             dir + "/operator.txt", "satsim-ground").Wait(120);
  ASSERT_EQ(op.exit_code, 0) << op.output;
  EXPECT_NE(op.output.find(std::to_string(n) + " accepted, 0 refused"), std::string::npos) << op.output;
  // The observer authenticates, but may not write the uplink topic.
  const Result obs = Launcher({"uplink", dir + "/plan.json", "--timeout-s", "20", "--identity", secdir + "/observer"}, 62,
                              dir + "/observer.txt", "satsim-ground").Wait(120);
  EXPECT_EQ(obs.exit_code, 2) << obs.output;
  EXPECT_NE(obs.output.find("cannot reach the FSW"), std::string::npos) << obs.output;
  EXPECT_NE(obs.output.find("CN=observer,O=satsim may not write"), std::string::npos) << obs.output;
  EXPECT_NE(obs.output.find("satsim/ground/uplink"), std::string::npos) << obs.output;
  // Another CA's operator authenticates with nobody: it finds no run (it counts only participants it
  // authenticated), and given the run's id it matches no reader.
  const std::vector<std::string> base = {"uplink", dir + "/plan.json", "--timeout-s", "8"};
  std::vector<std::string> args = base;
  args.insert(args.end(), {"--identity", other + "/operator"});
  const Result foreign = Launcher(args, 62, dir + "/foreign.txt", "satsim-ground").Wait(120);
  EXPECT_EQ(foreign.exit_code, 2) << foreign.output;
  EXPECT_NE(foreign.output.find("no run of scenario"), std::string::npos) << foreign.output;
  args.insert(args.end(), {"--run-id", "securityuplink"});
  const Result foreign_direct = Launcher(args, 62, dir + "/foreign_direct.txt", "satsim-ground").Wait(120);
  EXPECT_EQ(foreign_direct.exit_code, 2) << foreign_direct.output;
  EXPECT_NE(foreign_direct.output.find("nobody reads"), std::string::npos) << foreign_direct.output;
  // Without an identity: participant announcements are plain (DDS Security leaves them so), so it finds
  // the run; no endpoint matches, and it says why.
  const Result plain = Launcher(base, 62, dir + "/plain.txt", "satsim-ground").Wait(120);
  EXPECT_EQ(plain.exit_code, 2) << plain.output;
  EXPECT_NE(plain.output.find("nobody reads"), std::string::npos) << plain.output;
  EXPECT_NE(plain.output.find("--identity DIR/operator"), std::string::npos) << plain.output;
  const Result rr = run.Wait(600);
  ASSERT_EQ(rr.exit_code, 0) << rr.output;
  const auto m = ReadJson(dir + "/run/summary.json")["metrics"];
  // Only the operator's telecommands reached the ground station (a second copy would have been relayed
  // and NACKed as a repeat), and each was executed: the burns happened and used propellant.
  EXPECT_EQ(m["ground_telecommands_relayed"].get<size_t>(), n);
  EXPECT_EQ(m["fsw_tc_accepted"].get<size_t>(), n);
  EXPECT_EQ(m["fsw_tc_rejected"].get<size_t>(), 0u);
  EXPECT_EQ(m["fsw_tc_executed"].get<size_t>(), n);
  EXPECT_EQ(m["burns"].get<size_t>(), plan["burns"].size());
  EXPECT_GT(m["propellant_kg"].get<double>(), 0.0);
}

TEST(Security, ATamperedPermissionsFileStopsThatProcessAtStartUpNamingIt) {
  const std::string dir = TestDir("security_tampered");
  const std::string cut = SafeModeCut(dir, 300, "sec");
  SecurityInit(dir + "/sec", {cut}, 63, dir + "/init.txt");
  const std::string file = dir + "/sec/fsw/permissions.p7s";
  std::string text = ReadFile(file);
  const size_t at = text.find("satsim/dev/mtb/cmd");
  ASSERT_NE(at, std::string::npos);
  text[at + 7] = 'x';   // (one byte: the FSW would write satsim/xev/mtb/cmd)
  std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
  // The launcher checks every identity before it starts anything.
  const Result r = RunSatsim({"run", cut, "--out", dir + "/run", "--no-plots"}, 63, dir + "/run.txt");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("does not verify"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/run/truth.csv"));
  // The process itself, started by hand, refuses it too.
  const Result fsw = Launcher({"--scenario", cut, "--process", "fsw", "--out", dir + "/fsw"}, 63, dir + "/fsw.txt",
                              "satsim-fsw").Wait(60);
  EXPECT_NE(fsw.exit_code, 0) << fsw.output;
  EXPECT_NE(fsw.output.find(file), std::string::npos) << fsw.output;
}

// Server discovery cannot be secured with Fast DDS 2.9 (docs/security.md): refused before anything starts,
// saying why, instead of a run that times out in discovery. (--docker can: Docker.ASecuredRunInContainers….)
TEST(Security, AServerDiscoveredRunIsRefusedSayingWhy) {
  const std::string dir = TestDir("security_server");
  const std::string cut = ScenarioVariant("scenarios/tumble.yaml", dir + "/tumble_server.yaml", [](YAML::Node& r) {
    r["dds"]["discovery"] = "server";
  });
  SecurityInit(dir + "/sec", {cut}, 63, dir + "/init.txt");
  const Result r = RunSatsim({"run", cut, "--out", dir + "/run", "--no-plots", "--security", dir + "/sec"}, 63, dir + "/run.txt");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("a secured run discovers peer to peer only"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/run/summary.json"));
}

// A fleet secured by role and spacecraft (docs/security.md "Fleets"): each spacecraft's FSW process has a
// grant for its own spacecraft's partition only, and the 12 processes of safe_mode_fleet (a 120 s cut) still
// give every spacecraft the unsecured truth, byte for byte.
TEST(Security, AFleetSecuredBySpacecraftGivesTheUnsecuredTruth) {
  const std::string dir = TestDir("security_fleet");
  const std::string cut = ScenarioVariant("scenarios/safe_mode_fleet.yaml", dir + "/fleet_cut.yaml", [](YAML::Node& r) {
    r["scenario"]["duration_s"] = 120;
    r["scenario"].remove("plots");
    r["scenario"].remove("fleet_plots");
  });
  SecurityInit(dir + "/sec", {cut}, 84, dir + "/init.txt");
  const std::string xml = ReadFile(dir + "/sec/sat3_fsw/permissions.xml");
  EXPECT_NE(xml.find("<partition>satsim.run.*/sc3</partition>"), std::string::npos) << xml;
  EXPECT_EQ(xml.find("/sc5<"), std::string::npos) << xml;
  const std::string plain = dir + "/plain", secured = dir + "/secured";
  ExpectCompleted(RunSatsim({"run", cut, "--out", plain, "--no-plots", "--no-record"}, 84, plain + ".txt"), plain);
  ExpectCompleted(RunSatsim({"run", cut, "--out", secured, "--no-plots", "--no-record", "--security", dir + "/sec"}, 84,
                            secured + ".txt"),
                  secured);
  ExpectSameFleet(plain, secured, {"sat1", "sat2", "sat3", "sat4", "sat5", "sat6", "sat7", "sat8"}, "secured");
  EXPECT_EQ(ReadJson(secured + "/summary.json")["security"]["identities"]["sat3_fsw"], "CN=sat3_fsw,O=satsim");
}
