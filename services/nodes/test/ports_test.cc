// Every port of every node of the repository's scenarios is on a topic of the one topic table (topics.h),
// with the table's type and QoS kind: a port that declared a topic, type or QoS of its own fails here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>

#include "satsim/nodes/registry.h"
#include "satsim/runtime/topic_table.h"

using namespace satsim;
using namespace satsim::runtime;

TEST(Ports, EveryPortOfTheScenariosIsOnATopicOfTheTableWithItsTypeAndQos) {
  int scenarios = 0, ports = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    const Scenario sc = LoadScenario(e.path().string());
    ++scenarios;
    for (const auto& node : nodes::MakeAllNodes(sc)) {
      auto check = [&](const std::string& port, const std::string& topic, const TypeOps& ops, QosKind qos) {
        ++ports;
        const std::string where = e.path().filename().string() + ": node '" + node->name() + "' port '" + port + "'";
        const TopicRow* row = FindTopicRow(topic);
        ASSERT_NE(row, nullptr) << where << " is on '" << topic << "', which topics.h does not have";
        EXPECT_EQ(row->type_name, ops.type_name) << where;
        EXPECT_EQ(QosKindName(row->qos), std::string(QosKindName(qos))) << where;
      };
      for (const auto& in : node->inputs()) check(in->port(), in->topic(), in->ops(), in->qos());
      for (const auto& out : node->outputs()) check(out->port(), out->topic(), out->ops(), out->qos());
    }
  }
  EXPECT_GE(scenarios, 5);
  EXPECT_GT(ports, 50);
}

namespace {

// The header that documents each kind's ports.
const std::map<std::string, std::string>& HeaderOfKind() {
  static const std::map<std::string, std::string> m = {
      {"plant", "plant_node.h"},
      {"magnetometer", "magnetometer_node.h"},
      {"magnetometer_bridge", "device_nodes.h"},
      {"attitude_sensor", "device_nodes.h"},
      {"gnss", "device_nodes.h"},
      {"magnetorquer", "device_nodes.h"},
      {"cmg", "device_nodes.h"},
      {"solar_array_drive", "device_nodes.h"},
      {"thruster", "device_nodes.h"},
      {"fsw_safe_mode", "safe_mode_nodes.h"},
      {"safe_mode_evaluator", "safe_mode_nodes.h"},
      {"fsw_cmg_slew", "cmg_slew_nodes.h"},
      {"cmg_slew_evaluator", "cmg_slew_nodes.h"},
      {"fsw_orbit", "maintenance_nodes.h"},
      {"ground_station", "maintenance_nodes.h"},
      {"maintenance_evaluator", "maintenance_nodes.h"},
      {"fsw_monitor", "fsw_monitor_node.h"},
      {"replay", "replay_node.h"},
  };
  return m;
}

// "port dir topic type" rows of the table `// Ports of kind `K` ...` in a header.
std::set<std::string> DocumentedPorts(const std::string& header, const std::string& kind, bool* found) {
  std::ifstream f(std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/services/nodes/src/" + header);
  std::set<std::string> rows;
  *found = false;
  bool in_table = false;
  const std::regex row(R"(^//   (\w+) +(in|out) +(satsim/\S+) +(\w+)\b.*$)");
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("// Ports of kind `" + kind + "`", 0) == 0) {
      *found = in_table = true;
      continue;
    }
    if (!in_table) continue;
    std::smatch m;
    if (!std::regex_match(line, m, row)) break;
    rows.insert(m[1].str() + " " + m[2].str() + " " + m[3].str() + " " + m[4].str());
  }
  return rows;
}

}  // namespace

// Every node header opens with its kinds' port tables (port, direction, default topic, type, rate), as
// Basilisk documents its modules: here each table is checked against the ports the kind declares.
TEST(Ports, EveryKindsHeaderDocumentsExactlyItsPorts) {
  std::map<std::string, std::set<std::string>> declared;
  for (const auto& e : std::filesystem::directory_iterator(std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    const Scenario sc = LoadScenario(e.path().string());
    const auto built = nodes::MakeAllNodes(sc);
    for (size_t i = 0; i < built.size(); ++i) {
      auto& rows = declared[sc.nodes[i].kind];
      const std::string type_prefix = "satsim::msg::";
      for (const auto& in : built[i]->inputs()) {
        rows.insert(in->port() + " in " + in->topic() + " " + std::string(in->ops().type_name).substr(type_prefix.size()));
      }
      for (const auto& out : built[i]->outputs()) {
        rows.insert(out->port() + " out " + out->topic() + " " + std::string(out->ops().type_name).substr(type_prefix.size()));
      }
    }
  }
  for (const auto& kind : nodes::KnownKinds()) {
    auto h = HeaderOfKind().find(kind);
    ASSERT_NE(h, HeaderOfKind().end()) << "kind '" << kind << "' has no header in this test's map";
    bool found = false;
    const auto documented = DocumentedPorts(h->second, kind, &found);
    EXPECT_TRUE(found) << h->second << " has no table '// Ports of kind `" << kind << "`'";
    // replay's ports are the recording's; magnetometer_bridge needs its hardware: no repository scenario has them.
    if (kind == "replay" || kind == "magnetometer_bridge") continue;
    ASSERT_TRUE(declared.count(kind)) << "no repository scenario has a node of kind '" << kind << "'";
    std::string want;
    for (const auto& r : declared[kind]) want += "\n  " + r;
    EXPECT_EQ(documented, declared[kind]) << h->second << ", kind '" << kind << "' declares:" << want;
  }
}
