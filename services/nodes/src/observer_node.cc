#include "observer_node.h"

#include "satsim/nodes/registry.h"
#include "satsim/runtime/message_traits.h"
#include "satsim/runtime/topic_table.h"

namespace satsim::nodes {

using runtime::ConfigReader;
using runtime::NodeSpec;
using runtime::Scenario;

runtime::NodeDeclaration DeclareObserverNode(const NodeSpec& n, const Scenario& s) {
  ConfigReader r(n.config, n.path, s.file);
  if (!n.external) r.Fail("external", "must be true for kind 'observer': an observer is a program satsim does not start");
  const YAML::Node inputs = n.config["inputs"];
  if (!inputs || !inputs.IsSequence() || inputs.size() == 0 || inputs.size() > 32) {
    r.Fail("inputs", "must be a list of 1..32 topics of the topic table (docs/icd.md), e.g. [satsim/plant/truth]");
  }
  runtime::PortTable ports;
  for (const auto& t : inputs) {
    const std::string topic = t.IsScalar() ? t.Scalar() : YAML::Dump(t);
    const runtime::TopicRow* row = runtime::FindTopicRow(topic);
    const runtime::TypeOps* ops = row ? runtime::FindTypeOps(row->type_name) : nullptr;
    if (!row || row->per_process || !ops) {
      r.Fail("inputs", "names '" + topic + "', which is not a topic of the topic table (docs/icd.md)");
    }
    for (const auto& p : ports) {
      if (p.topic == topic) r.Fail("inputs", "names '" + topic + "' twice");
    }
    ports.push_back({topic, runtime::PortDecl::kIn, topic, ops, row->qos, runtime::OutputRate::kAsWritten});
  }
  return {n.name, ports, /*every_step=*/true, /*fixed_interval=*/false};
}
std::unique_ptr<runtime::Node> MakeObserverNode(const NodeSpec& n, const Scenario& s) {
  ConfigReader(n.config, n.path, s.file)
      .Fail("kind", "= 'observer' is a program outside satsim (external: true): satsim cannot run it");
  return nullptr;
}

}  // namespace satsim::nodes
