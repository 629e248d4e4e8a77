// Every port of every node of the repository's scenarios is on a topic of the one topic table (topics.h),
// with the table's type and QoS kind: a port that declared a topic, type or QoS of its own fails here.
#include <gtest/gtest.h>

#include <filesystem>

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
