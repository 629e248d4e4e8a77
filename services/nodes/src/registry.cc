#include "satsim/nodes/registry.h"

#include <cctype>

#include <functional>
#include <map>

#include "device_nodes.h"
#include "fsw_monitor_node.h"
#include "magnetometer_node.h"
#include "plant_node.h"
#include "maintenance_nodes.h"
#include "safe_mode_nodes.h"
#include "cmg_slew_nodes.h"
#include "replay_node.h"

namespace satsim::nodes {

using runtime::ConfigReader;
using runtime::NodeSpec;
using runtime::Scenario;
using runtime::ScenarioError;

namespace {
struct Kind {
  std::string executable;
  std::function<std::unique_ptr<runtime::Node>(const NodeSpec&, const Scenario&)> make;
};

const std::map<std::string, Kind>& Kinds() {
  static const std::map<std::string, Kind> kinds = {
      {"plant", {"satsim-plant", [](const NodeSpec& n, const Scenario& s) { return MakePlantNode(n, s); }}},
      {"magnetometer",
       {"satsim-devices", [](const NodeSpec& n, const Scenario& s) { return MakeMagnetometerNode(n, s); }}},
      {"attitude_sensor",
       {"satsim-devices", [](const NodeSpec& n, const Scenario& s) { return MakeAttitudeSensorNode(n, s); }}},
      {"fsw_cmg_slew", {"satsim-fsw", [](const NodeSpec& n, const Scenario& s) { return MakeCmgSlewNode(n, s); }}},
      {"cmg_slew_evaluator",
       {"satsim-plant", [](const NodeSpec& n, const Scenario& s) { return MakeCmgSlewEvaluatorNode(n, s); }}},
      {"gnss", {"satsim-devices", [](const NodeSpec& n, const Scenario& s) { return MakeGnssNode(n, s); }}},
      {"magnetorquer",
       {"satsim-devices", [](const NodeSpec& n, const Scenario& s) { return MakeMagnetorquerNode(n, s); }}},
      {"cmg", {"satsim-devices", [](const NodeSpec& n, const Scenario& s) { return MakeCmgNode(n, s); }}},
      {"solar_array_drive",
       {"satsim-devices", [](const NodeSpec& n, const Scenario& s) { return MakeSolarArrayDriveNode(n, s); }}},
      {"thruster", {"satsim-devices", [](const NodeSpec& n, const Scenario& s) { return MakeThrusterNode(n, s); }}},
      {"magnetometer_bridge",
       {"satsim-devices", [](const NodeSpec& n, const Scenario& s) { return MakeMagnetometerBridgeNode(n, s); }}},
      {"fsw_safe_mode", {"satsim-fsw", [](const NodeSpec& n, const Scenario& s) { return MakeSafeModeNode(n, s); }}},
      {"safe_mode_evaluator",
       {"satsim-plant", [](const NodeSpec& n, const Scenario& s) { return MakeSafeModeEvaluatorNode(n, s); }}},
      {"replay", {"satsim-plant", [](const NodeSpec& n, const Scenario& s) { return MakeReplayNode(n, s); }}},
      {"fsw_orbit", {"satsim-fsw", [](const NodeSpec& n, const Scenario& s) { return MakeOrbitFswNode(n, s); }}},
      {"ground_station",
       {"satsim-ground", [](const NodeSpec& n, const Scenario& s) { return MakeGroundStationNode(n, s); }}},
      {"maintenance_evaluator",
       {"satsim-plant", [](const NodeSpec& n, const Scenario& s) { return MakeMaintenanceEvaluatorNode(n, s); }}},
      {"fsw_monitor", {"satsim-fsw", [](const NodeSpec& n, const Scenario& s) { return MakeFswMonitorNode(n, s); }}},
  };
  return kinds;
}
}  // namespace

ConfigReader NodeConfig(const NodeSpec& spec, const Scenario& scenario) {
  ConfigReader r(spec.config, "nodes." + spec.name, scenario.file);
  for (const char* k : {"name", "kind", "process", "lookahead", "on_loss", "wiring", "instance"}) r.Has(k);
  return r;
}

namespace {
// A topic name a port may be bound to: 1..127 characters of [A-Za-z0-9_/], not starting or ending with '/'.
bool ValidTopic(const std::string& t) {
  if (t.empty() || t.size() > 127 || t.front() == '/' || t.back() == '/') return false;
  for (char c : t) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/')) return false;
  }
  return true;
}

// The scenario's wiring of a node (`wiring: {port: topic, ...}`): each named port is bound to its topic
// instead of its default. An unknown port, a repeated one or a malformed topic is refused, naming the field.
void ApplyWiring(runtime::Node& node, const NodeSpec& spec, const Scenario& scenario) {
  const YAML::Node topics = spec.config["wiring"];
  if (!topics) return;
  ConfigReader r(spec.config, "nodes." + spec.name, scenario.file);
  if (!topics.IsMap()) r.Fail("wiring", "must be a mapping of port names to topics, e.g. {meas: satsim/dev/mag_b/meas}");
  ConfigReader t(topics, "nodes." + spec.name + ".wiring", scenario.file);
  std::string ports;
  for (const auto& in : node.inputs()) ports += (ports.empty() ? "" : ", ") + in->port();
  for (const auto& out : node.outputs()) ports += (ports.empty() ? "" : ", ") + out->port();
  for (const auto& kv : topics) {
    const std::string port = kv.first.as<std::string>();
    const std::string topic = t.String(port);
    if (!ValidTopic(topic)) t.Fail(port, "= '" + topic + "' is not a topic name (1..127 of [A-Za-z0-9_/])");
    bool bound = false;
    for (const auto& in : node.inputs()) {
      if (in->port() == port) in->BindTopic(topic), bound = true;
    }
    for (const auto& out : node.outputs()) {
      if (out->port() == port) out->BindTopic(topic), bound = true;
    }
    if (!bound) t.Fail(port, "is not a port of kind '" + spec.kind + "' (its ports: " + ports + ")");
  }
  t.Finish();
}
}  // namespace

std::unique_ptr<runtime::Node> MakeNode(const NodeSpec& spec, const Scenario& scenario) {
  auto it = Kinds().find(spec.kind);
  if (it == Kinds().end()) {
    std::string known;
    for (const auto& k : KnownKinds()) known += (known.empty() ? "" : ", ") + k;
    ConfigReader(spec.config, "nodes." + spec.name, scenario.file).Fail("kind", "= '" + spec.kind +
                                                                                    "' is not a known node kind (" +
                                                                                    known + ")");
  }
  auto node = it->second.make(spec, scenario);
  ApplyWiring(*node, spec, scenario);
  node->SetInstance(spec.instance);
  return node;
}

std::vector<std::unique_ptr<runtime::Node>> MakeAllNodes(const Scenario& scenario) {
  std::vector<std::unique_ptr<runtime::Node>> out;
  for (const auto& spec : scenario.nodes) out.push_back(MakeNode(spec, scenario));
  return out;
}

std::string ExecutableForKind(const std::string& kind) {
  auto it = Kinds().find(kind);
  return it == Kinds().end() ? "" : it->second.executable;
}

std::vector<std::string> KnownKinds() {
  std::vector<std::string> out;
  for (const auto& [k, v] : Kinds()) out.push_back(k);
  return out;
}

void ValidateScenario(const Scenario& scenario) {
  std::map<std::string, std::string> exe_of_process;
  std::map<std::string, std::pair<std::string, std::string>> type_of_topic;   // topic -> (type, "node.port")
  for (const auto& spec : scenario.nodes) {
    const auto node = MakeNode(spec, scenario);
    // One type per topic, whatever the wiring.
    const auto check = [&](const std::string& topic, const std::string& type, const std::string& port) {
      auto [at, fresh] = type_of_topic.emplace(topic, std::make_pair(type, spec.name + "." + port));
      if (!fresh && at->second.first != type) {
        ConfigReader(spec.config, "nodes." + spec.name, scenario.file)
            .Fail("wiring", "port '" + port + "' (" + type + ") is on topic " + topic + ", which port '" +
                                at->second.second + "' uses with type " + at->second.first + ": one type per topic");
      }
    };
    for (const auto& in : node->inputs()) check(in->topic(), in->ops().type_name, in->port());
    for (const auto& out : node->outputs()) check(out->topic(), out->ops().type_name, out->port());
    const std::string exe = ExecutableForKind(spec.kind);
    auto [it, inserted] = exe_of_process.emplace(spec.process, exe);
    if (!inserted && it->second != exe) {
      ConfigReader(spec.config, "nodes." + spec.name, scenario.file)
          .Fail("process", "= '" + spec.process + "' mixes node kinds of " + it->second + " and " + exe +
                               ": a process hosts the nodes of one executable");
    }
  }
}

}  // namespace satsim::nodes
