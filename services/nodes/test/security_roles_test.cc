// The DDS Security roles derived from each reference scenario's declared ports (docs/security.md), checked
// against the rules the issue states in words: only the ground station and the operator write
// telecommands; only the FSW the ACKs and FSW topics; only the plant truth and environment; no two
// processes write one topic; the recorder writes only its READY and reads everything; the observer writes
// nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "satsim/nodes/registry.h"
#include "satsim/nodes/security_roles.h"
#include "satsim/runtime/topics.h"

using namespace satsim;

namespace {

bool ClockOrTap(const std::string& t) {
  return t.rfind("satsim/clock/", 0) == 0 || t.rfind("satsim/record/tap/", 0) == 0 || t.rfind("satsim/frame/", 0) == 0;
}

std::vector<std::string> ReferenceScenarios() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/scenarios")) {
    if (e.path().extension() == ".yaml") out.push_back(e.path().string());
  }
  return out;
}

}  // namespace

TEST(SecurityRoles, EveryReferenceScenarioFollowsTheWritingRules) {
  const auto scenarios = ReferenceScenarios();
  ASSERT_GE(scenarios.size(), 5u);
  for (const auto& path : scenarios) {
    SCOPED_TRACE(path);
    const runtime::Scenario sc = runtime::LoadScenario(path);
    std::map<std::string, std::set<std::string>> executables;   // process -> executables of its nodes
    for (const auto& n : sc.nodes) executables[n.process].insert(nodes::ExecutableForKind(n.kind));
    const auto roles = nodes::SecurityRoles(sc);
    ASSERT_EQ(roles.size(), sc.Processes().size() + 4);
    std::map<std::string, std::string> writer_of;
    std::set<std::string> every_written;
    const security::RoleTopics* recorder = nullptr;
    for (const auto& r : roles) {
      if (r.role == "recorder") recorder = &r;
      if (r.role == "observer" || r.role == "console") EXPECT_TRUE(r.publish.empty());
      if (r.role == "recorder") EXPECT_EQ(r.publish, std::set<std::string>{topics::kRecorderReady});
      if (r.role == "operator") {
        EXPECT_EQ(r.publish, (std::set<std::string>{topics::kTelecommand, topics::kGroundUplink, topics::kGroundUplinkImmediate}));
        continue;   // (the one role that shares a topic with a process: the ground station's satsim/tc)
      }
      for (const auto& t : r.publish) {
        every_written.insert(t);
        // (satsim/dev/failure/status is every device's, keyed by device: docs/security.md says what that allows.)
        // (A fleet: each spacecraft's processes write their own instances of the same topics; one role per topic
        // and spacecraft.)
        std::set<std::string> fleet_of_role;
        for (const auto& n : sc.nodes) {
          if (n.process == r.role) fleet_of_role.insert(n.spacecraft);
        }
        const std::string key = t + (fleet_of_role.size() == 1 ? "@" + *fleet_of_role.begin() : "");
        if (t != topics::kDeviceFailureStatus) {
          EXPECT_TRUE(writer_of.emplace(key, r.role).second) << t << " written by " << r.role << " and " << writer_of[key];
        }
        if (ClockOrTap(t) && t != topics::kStepBegin) {
          EXPECT_NE(t.find("/" + r.role), std::string::npos) << r.role << " writes another's " << t;
          continue;
        }
        const auto& exes = executables[r.role];
        if (t == topics::kTelecommand) {   // the ground station, or the CCSDS ground link (docs/ground-link.md)
          EXPECT_TRUE(exes.count("satsim-ground") || exes.count("satsim-ground-link")) << r.role << " writes " << t;
        } else if (t == topics::kGroundUplink || t == topics::kCorrectionPlan) {
          EXPECT_TRUE(exes.count("satsim-ground")) << r.role << " writes " << t;
        } else if (t == topics::kTelecommandAck || t.rfind("satsim/fsw/", 0) == 0) {
          EXPECT_TRUE(exes.count("satsim-fsw")) << r.role << " writes " << t;
        } else if (t == topics::kPlantTruth || t == topics::kEnvironment || t == topics::kStepBegin) {
          EXPECT_TRUE(exes.count("satsim-plant")) << r.role << " writes " << t;
        }
      }
    }
    ASSERT_NE(recorder, nullptr);
    for (const auto& t : every_written) EXPECT_TRUE(recorder->subscribe.count(t)) << "the recorder cannot read " << t;
  }
}

TEST(SecurityRoles, TheSafeModeFswWritesCommandsAndReadsMeasurementsNothingElse) {
  const runtime::Scenario sc = runtime::LoadScenario(std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/scenarios/safe_mode_sso.yaml");
  for (const auto& r : nodes::SecurityRoles(sc)) {
    if (r.role != "fsw") continue;
    EXPECT_TRUE(r.publish.count(topics::kMtbCommand));
    EXPECT_FALSE(r.publish.count(topics::kPlantTruth));
    EXPECT_FALSE(r.publish.count(topics::kStepBegin));   // (the plant's process is the clock)
    EXPECT_TRUE(r.subscribe.count(topics::kMagnetometerMeas));
    EXPECT_FALSE(r.subscribe.count(topics::kPlantTruth));   // the FSW never sees the truth
    return;
  }
  FAIL() << "no fsw role";
}

TEST(SecurityRoles, AProcessNamedLikeARoleIsRefused) {
  runtime::Scenario sc = runtime::LoadScenario(std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/scenarios/tumble.yaml");
  const std::string old = sc.nodes.back().process;
  for (auto& n : sc.nodes) {
    if (n.process == old) n.process = "observer";
  }
  try {
    nodes::SecurityRoles(sc);
    FAIL() << "a process named observer was accepted";
  } catch (const runtime::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("has the name of a satsim security role"), std::string::npos) << e.what();
  }
}

// A fleet (docs/security.md "Fleets"): each spacecraft's FSW process is granted its spacecraft's partition only
// (its tap and the clock's step_begin in the run's); the plant (the clock) and the processes shared by every
// spacecraft keep every partition.
TEST(SecurityRoles, AFleetSpacecraftsProcessIsGrantedItsSpacecraftsPartitionOnly) {
  const runtime::Scenario sc = runtime::LoadScenario(std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/scenarios/safe_mode_fleet.yaml");
  int spacecraft_roles = 0;
  for (const auto& r : nodes::SecurityRoles(sc)) {
    if (r.role.size() == 8 && r.role.rfind("sat", 0) == 0 && r.role.substr(4) == "_fsw") {
      ++spacecraft_roles;
      EXPECT_EQ(r.spacecraft, r.role[3] - '0') << r.role;
      EXPECT_EQ(r.run_wide, (std::set<std::string>{"satsim/record/tap/" + r.role, topics::kStepBegin})) << r.role;
      EXPECT_EQ(r.PartitionOf(topics::kMtbCommand), "satsim.run.*/sc" + r.role.substr(3, 1));
    } else {
      EXPECT_EQ(r.spacecraft, 0) << r.role;   // plant (the clock), sensors, actuators, evaluators, people
    }
  }
  EXPECT_EQ(spacecraft_roles, 8);
}
