// Scenario validation: good files load; bad ones fail with the file, line, field and the limit.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "satsim/nodes/registry.h"
#include "satsim/runtime/scenario.h"

using namespace satsim;

namespace {

std::string SourceDir() {
  const char* s = std::getenv("SATSIM_SOURCE_DIR");
  return s ? s : SATSIM_SOURCE_DIR_DEFAULT;
}

// CTest runs tests in parallel processes: every file name carries the test's name and the pid.
std::string WriteTemp(const std::string& name, const std::string& text) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string dir = ::testing::TempDir() + "/satsim-scenario-" + info->name() + "-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

const char* kGood = R"(scenario:
  name: t
  epoch_utc: 2026-03-20T12:00:00Z
  duration_s: 10
nodes:
  - name: plant
    kind: plant
    orbit: {altitude_km: 720, inclination_deg: 98.26}
    attitude: {inertia_diag_kgm2: [1, 2, 3]}
  - name: mag
    kind: magnetometer
    process: devices
    noise_sigma_nT: 10
  - name: fsw
    kind: fsw_monitor
)";

// Loads and fully validates; returns the error text ("" when valid).
std::string ErrorOf(const std::string& text) {
  const std::string path = WriteTemp("s", text);
  try {
    const runtime::Scenario s = runtime::LoadScenario(path);
    nodes::ValidateScenario(s);
    return "";
  } catch (const runtime::ScenarioError& e) {
    return e.what();
  }
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

}  // namespace

TEST(Scenario, RepositoryScenariosAreValid) {
  for (const char* f : {"scenarios/tumble.yaml"}) {
    const runtime::Scenario s = runtime::LoadScenario(SourceDir() + "/" + f);
    EXPECT_NO_THROW(nodes::ValidateScenario(s)) << f;
  }
}

TEST(Scenario, GoodFileLoads) {
  const runtime::Scenario s = runtime::LoadScenario(WriteTemp("good", kGood));
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.duration_ns, 10'000'000'000LL);
  ASSERT_EQ(s.nodes.size(), 3u);
  EXPECT_EQ(s.nodes[1].process, "devices");
  EXPECT_EQ(s.nodes[2].process, "fsw");
  EXPECT_EQ(s.Processes().size(), 3u);
  EXPECT_EQ(s.mode, runtime::TimeMode::kLockstep);
  EXPECT_DOUBLE_EQ(s.node_timeout_s, 5.0);
  EXPECT_EQ(ErrorOf(kGood), "");
}

// A scenario's node list edited as a vector (an entry inserted, the list replaced by a subset) keeps every
// entry's own configuration: YAML::Node's assignment writes through to the node it refers to, which would
// rewrite the shifted entries' mappings in the document; NodeSpec's assignment rebinds instead.
TEST(Scenario, EditingTheNodeListKeepsEachEntrysConfiguration) {
  runtime::Scenario s = runtime::LoadScenario(WriteTemp("edit", kGood));
  s.nodes.reserve(8);   // (an insert without reallocation shifts entries by assignment)
  runtime::NodeSpec extra;
  extra.name = "extra";
  extra.kind = "fsw_monitor";
  extra.config = YAML::Node(YAML::NodeType::Map);
  s.nodes.insert(s.nodes.begin(), extra);
  ASSERT_EQ(s.nodes.size(), 4u);
  EXPECT_EQ(s.nodes[2].name, "mag");
  EXPECT_EQ(s.nodes[2].config["noise_sigma_nT"].as<double>(), 10.0);
  EXPECT_TRUE(s.nodes[1].config["orbit"].IsMap());
  EXPECT_FALSE(s.nodes[0].config["orbit"]);
  std::vector<runtime::NodeSpec> subset = {s.nodes[2], s.nodes[3]};
  s.nodes = subset;   // (element-wise assignment over the old entries)
  EXPECT_EQ(s.nodes[0].config["noise_sigma_nT"].as<double>(), 10.0);
  // The document itself is as loaded: the plant's mapping is still the plant's.
  EXPECT_TRUE(s.root["nodes"][0]["orbit"].IsMap());
  EXPECT_EQ(s.root["nodes"][1]["noise_sigma_nT"].as<double>(), 10.0);
}

TEST(Scenario, OutOfRangeNamesFileLineFieldAndRange) {
  const std::string e = ErrorOf(Replace(kGood, "noise_sigma_nT: 10", "noise_sigma_nT: -3"));
  EXPECT_NE(e.find("s.yaml:13:"), std::string::npos) << e;
  EXPECT_NE(e.find("nodes.mag.noise_sigma_nT = -3 is out of range [0, 1e+06]"), std::string::npos) << e;
}

TEST(Scenario, MissingFieldIsNamed) {
  const std::string e = ErrorOf(Replace(kGood, "  duration_s: 10\n", ""));
  EXPECT_NE(e.find("scenario.duration_s is required but missing"), std::string::npos) << e;
}

TEST(Scenario, UnknownFieldIsRejectedWithTheKnownOnes) {
  const std::string e = ErrorOf(Replace(kGood, "noise_sigma_nT: 10", "noize_sigma_nT: 10"));
  EXPECT_NE(e.find("nodes.mag.noize_sigma_nT is not a known field"), std::string::npos) << e;
  EXPECT_NE(e.find("noise_sigma_nT"), std::string::npos) << e;
}

TEST(Scenario, BadValuesAreRejected) {
  EXPECT_NE(ErrorOf(Replace(kGood, "2026-03-20T12:00:00Z", "2026-02-30T12:00:00Z")).find("scenario.epoch_utc"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kGood, "kind: fsw_monitor", "kind: warp_drive")).find("is not a known node kind"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kGood, "name: fsw", "name: mag")).find("is used by another node"), std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kGood, "name: fsw", "name: FSW!")).find("[a-z0-9_-]"), std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kGood, "duration_s: 10", "duration_s: ten")).find("is not a number"), std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kGood, "inertia_diag_kgm2: [1, 2, 3]", "inertia_diag_kgm2: [1, 2]"))
                .find("must be a list of 3 numbers"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kGood, "    kind: fsw_monitor\n", "    kind: fsw_monitor\n    process: devices\n"))
                .find("mixes node kinds"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kGood, "    kind: plant\n", "    kind: plant\n    lookahead: true\n"))
                .find("cannot be set on the plant"),
            std::string::npos);
}

TEST(Scenario, ThePlantMustComeFirstAndBeUnique) {
  const std::string no_plant = Replace(Replace(kGood, "kind: plant", "kind: fsw_monitor"),
                                       "    orbit: {altitude_km: 720, inclination_deg: 98.26}\n"
                                       "    attitude: {inertia_diag_kgm2: [1, 2, 3]}\n",
                                       "");
  EXPECT_NE(ErrorOf(no_plant).find("exactly one node of kind 'plant'"), std::string::npos) << ErrorOf(no_plant);
}

TEST(Scenario, YamlSyntaxErrorHasALine) {
  const std::string e = ErrorOf("scenario:\n  name: [unclosed\n");
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
  EXPECT_TRUE(std::regex_search(e, std::regex(R"(s\.yaml:\d+:\d+:)"))) << e;
}

TEST(Scenario, MissingFileIsReported) {
  try {
    runtime::LoadScenario("/nonexistent/x.yaml");
    FAIL();
  } catch (const runtime::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(Scenario, DomainIdOverrideIsValidated) {
  const runtime::Scenario s = runtime::LoadScenario(WriteTemp("good2", kGood));
  setenv("SATSIM_DOMAIN_ID", "17", 1);
  EXPECT_EQ(runtime::EffectiveDomainId(s), 17);
  setenv("SATSIM_DOMAIN_ID", "300", 1);
  EXPECT_THROW(runtime::EffectiveDomainId(s), runtime::ScenarioError);
  unsetenv("SATSIM_DOMAIN_ID");
  EXPECT_EQ(runtime::EffectiveDomainId(s), 0);
}

// Issue 17: a second key is refused (YAML would keep the first silently), with both lines named.
TEST(Scenario, DuplicateKeysAreRefusedWithBothLines) {
  EXPECT_NE(ErrorOf(Replace(kGood, "  duration_s: 10\n", "  duration_s: 10\n  duration_s: 20\n"))
                .find("s.yaml:5: duplicate key 'duration_s' (first at line 4)"),
            std::string::npos)
      << ErrorOf(Replace(kGood, "  duration_s: 10\n", "  duration_s: 10\n  duration_s: 20\n"));
  // In a nested flow mapping too.
  EXPECT_NE(ErrorOf(Replace(kGood, "{altitude_km: 720,", "{altitude_km: 720, altitude_km: 800,")).find("duplicate key 'altitude_km'"),
            std::string::npos);
}

// plots: a list of paths inside the scenario's folder (or absolute); anything else named.
TEST(Scenario, PlotsMustBeAListOfScriptsInsideTheScenariosFolder) {
  const std::string with = "  duration_s: 10\n  plots: ";
  EXPECT_NE(ErrorOf(Replace(kGood, "  duration_s: 10\n", with + "5\n")).find("scenario.plots must be a list of gnuplot script paths"),
            std::string::npos) << ErrorOf(Replace(kGood, "  duration_s: 10\n", with + "5\n"));
  const std::string map_error = ErrorOf(Replace(kGood, "  duration_s: 10\n", with + "{a: b}\n"));
  EXPECT_NE(map_error.find("s.yaml:"), std::string::npos) << map_error;
  EXPECT_NE(map_error.find("plots must be a list"), std::string::npos) << map_error;
  EXPECT_NE(ErrorOf(Replace(kGood, "  duration_s: 10\n", with + "[[a]]\n")).find("(strings)"), std::string::npos);
  const std::string escape = ErrorOf(Replace(kGood, "  duration_s: 10\n", with + "[../../../etc/passwd]\n"));
  EXPECT_NE(escape.find("leaves the scenario's folder"), std::string::npos) << escape;
  // Inside the folder and absolute: accepted (the file must exist).
  const std::string good = WriteTemp("g", kGood);
  const std::string dir = std::filesystem::path(good).parent_path().string();
  std::ofstream(dir + "/fig.gp") << "print 1\n";
  EXPECT_EQ(ErrorOf(Replace(kGood, "  duration_s: 10\n", with + "[fig.gp]\n")), "");
  EXPECT_EQ(ErrorOf(Replace(kGood, "  duration_s: 10\n", with + "[" + dir + "/fig.gp]\n")), "");
}
