#include "satsim/nodes/registry.h"

#include <cctype>

#include <functional>
#include <map>
#include <set>
#include <stdexcept>

#include "device_kinds.h"
#include "fsw_monitor_node.h"
#include "magnetometer_node.h"
#include "plant_node.h"
#include "maintenance_nodes.h"
#include "safe_mode_nodes.h"
#include "cmg_slew_nodes.h"
#include "observer_node.h"
#include "replay_node.h"

namespace satsim::nodes {

using runtime::ConfigReader;
using runtime::NodeSpec;
using runtime::Scenario;
using runtime::ScenarioError;

namespace {
using Declare = std::function<runtime::NodeDeclaration(const NodeSpec&, const Scenario&)>;
using Make = std::function<std::unique_ptr<runtime::Node>(const NodeSpec&, const Scenario&)>;
struct Kind {
  std::string executable;
  Make make;
  Declare declare;   // the node's ports (before wiring) and every_step, read from the kind, not from a built node
  bool ports_from_data = false;   // (replay) the ports come from a file the node reads: declaring builds it
};

// Whether a kind's Step always asks for t + its period (Node::AsksFixedInterval).
enum Interval : bool { kOwnTimes = false, kFixedInterval = true };
// A kind whose ports are fixed by its table.
Declare Fixed(const runtime::PortTable& (*table)(), Interval interval = kOwnTimes, bool every_step = false) {
  return [table, every_step, interval](const NodeSpec& n, const Scenario&) {
    return runtime::NodeDeclaration{n.name, table(), every_step, interval == kFixedInterval};
  };
}
// A device kind that may run at every step (`every_step: true`, gnss and thruster).
Declare EveryStepOption(const runtime::PortTable& (*table)(), Interval interval) {
  return [table, interval](const NodeSpec& n, const Scenario& s) {
    ConfigReader r(n.config, n.path, s.file);
    return runtime::NodeDeclaration{n.name, table(), r.Bool("every_step", false), interval == kFixedInterval};
  };
}
// The plant: the `attitude` input only with models.ideal_attitude.
runtime::NodeDeclaration DeclarePlant(const NodeSpec& n, const Scenario& s) {
  bool ideal_attitude = false;
  if (n.config["models"] && n.config["models"].IsMap()) {
    ideal_attitude = ConfigReader(n.config["models"], n.path + ".models", s.file).Bool("ideal_attitude", false);
  }
  // In a fleet the clock is the first spacecraft's plant; every other plant runs at every step, as the clock does.
  return {n.name, PlantPorts(ideal_attitude), n.name != s.ClockNode().name, false};
}
// A replay's ports are the recorded topics it stands in for: learning them means reading the recording.
runtime::NodeDeclaration DeclareReplay(const NodeSpec& n, const Scenario& s) {
  return MakeReplayNode(n, s)->Declaration();
}

const std::map<std::string, Kind>& Kinds() {
  static const std::map<std::string, Kind> kinds = {
      {"plant", {"satsim-plant", MakePlantNode, DeclarePlant}},
      {"magnetometer", {"satsim-devices", MakeMagnetometerNode, Fixed(MagnetometerPorts, kFixedInterval)}},
      {"attitude_sensor", {"satsim-devices", MakeAttitudeSensorNode, Fixed(AttitudeSensorPorts, kFixedInterval)}},
      {"fsw_cmg_slew", {"satsim-fsw", MakeCmgSlewNode, Fixed(CmgSlewPorts)}},
      {"cmg_slew_evaluator", {"satsim-plant", MakeCmgSlewEvaluatorNode, Fixed(CmgSlewEvaluatorPorts)}},
      {"gnss", {"satsim-devices", MakeGnssNode, EveryStepOption(GnssPorts, kFixedInterval)}},
      {"magnetorquer", {"satsim-devices", MakeMagnetorquerNode, Fixed(MagnetorquerPorts, kFixedInterval)}},
      {"cmg", {"satsim-devices", MakeCmgNode, Fixed(CmgPorts, kFixedInterval)}},
      {"solar_array_drive", {"satsim-devices", MakeSolarArrayDriveNode, Fixed(SolarArrayDrivePorts, kFixedInterval)}},
      {"thruster", {"satsim-devices", MakeThrusterNode, EveryStepOption(ThrusterPorts, kOwnTimes)}},
      {"magnetometer_bridge", {"satsim-devices", MakeMagnetometerBridgeNode, Fixed(MagnetometerBridgePorts, kFixedInterval)}},
      {"gnss_nmea_bridge", {"satsim-devices", MakeGnssNmeaBridgeNode, Fixed(GnssNmeaBridgePorts)}},
      {"fsw_safe_mode", {"satsim-fsw", MakeSafeModeNode, Fixed(SafeModePorts)}},
      {"safe_mode_evaluator", {"satsim-plant", MakeSafeModeEvaluatorNode, Fixed(SafeModeEvaluatorPorts)}},
      {"replay", {"satsim-plant", MakeReplayNode, DeclareReplay, /*ports_from_data=*/true}},
      {"fsw_orbit", {"satsim-fsw", MakeOrbitFswNode, Fixed(OrbitFswPorts)}},
      {"ground_station", {"satsim-ground", MakeGroundStationNode, Fixed(GroundStationPorts)}},
      {"ccsds_link", {"satsim-ground-link", MakeCcsdsLinkNode, Fixed(CcsdsLinkPorts)}},
      {"maintenance_evaluator",
       {"satsim-plant", MakeMaintenanceEvaluatorNode, Fixed(MaintenanceEvaluatorPorts, kOwnTimes, /*every_step=*/true)}},
      {"contact_evaluator",
       {"satsim-plant", MakeContactEvaluatorNode, Fixed(ContactEvaluatorPorts, kOwnTimes, /*every_step=*/true)}},
      {"fsw_monitor", {"satsim-fsw", MakeFswMonitorNode, Fixed(FswMonitorPorts, kFixedInterval)}},
      {"observer", {"(external)", MakeObserverNode, DeclareObserverNode}},
  };
  return kinds;
}

const Kind& KindOf(const NodeSpec& spec, const Scenario& scenario) {
  auto it = Kinds().find(spec.kind);
  if (it == Kinds().end()) {
    std::string known;
    for (const auto& k : KnownKinds()) known += (known.empty() ? "" : ", ") + k;
    ConfigReader(spec.config, spec.path, scenario.file)
        .Fail("kind", "= '" + spec.kind + "' is not a known node kind (" + known + ")");
  }
  return it->second;
}
}  // namespace

ConfigReader NodeConfig(const NodeSpec& spec, const Scenario& scenario) {
  ConfigReader r(spec.config, spec.path, scenario.file);
  for (const char* k : {"name", "kind", "process", "lookahead", "on_loss", "wiring", "instance", "external"}) r.Has(k);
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
void ApplyWiring(runtime::NodeDeclaration& d, const NodeSpec& spec, const Scenario& scenario) {
  const YAML::Node topics = spec.config["wiring"];
  if (!topics) return;
  ConfigReader r(spec.config, spec.path, scenario.file);
  if (!topics.IsMap()) r.Fail("wiring", "must be a mapping of port names to topics, e.g. {meas: satsim/dev/mag_b/meas}");
  ConfigReader t(topics, spec.path + ".wiring", scenario.file);
  std::string ports;
  for (const auto& p : d.ports) ports += (ports.empty() ? "" : ", ") + p.port;
  for (const auto& kv : topics) {
    const std::string port = kv.first.as<std::string>();
    const std::string topic = t.String(port);
    if (!ValidTopic(topic)) t.Fail(port, "= '" + topic + "' is not a topic name (1..127 of [A-Za-z0-9_/])");
    bool bound = false;
    for (auto& p : d.ports) {
      if (p.port == port) p.topic = topic, bound = true;
    }
    if (!bound) t.Fail(port, "is not a port of kind '" + spec.kind + "' (its ports: " + ports + ")");
  }
  t.Finish();
}
}  // namespace

runtime::NodeDeclaration DeclareNode(const NodeSpec& spec, const Scenario& scenario) {
  runtime::NodeDeclaration d = KindOf(spec, scenario).declare(spec, scenario);
  ApplyWiring(d, spec, scenario);
  return d;
}

std::vector<runtime::NodeDeclaration> DeclareAllNodes(const Scenario& scenario) {
  std::vector<runtime::NodeDeclaration> out;
  for (const auto& spec : scenario.nodes) out.push_back(DeclareNode(spec, scenario));
  return out;
}

std::unique_ptr<runtime::Node> MakeNode(const NodeSpec& spec, const Scenario& scenario) {
  const Kind& kind = KindOf(spec, scenario);
  auto node = kind.make(spec, scenario);
  runtime::NodeDeclaration d = kind.ports_from_data ? node->Declaration() : kind.declare(spec, scenario);
  // The node declares its ports from its kind's table: what it built must be what the kind declares.
  const std::string differs = node->Declaration().Difference(d);
  if (!differs.empty()) {
    throw std::logic_error("node kind '" + spec.kind + "' builds other ports than it declares: " + differs);
  }
  ApplyWiring(d, spec, scenario);
  for (const auto& p : d.ports) {
    for (const auto& in : node->inputs()) {
      if (p.direction == runtime::PortDecl::kIn && in->port() == p.port) in->BindTopic(p.topic);
    }
    for (const auto& out : node->outputs()) {
      if (p.direction == runtime::PortDecl::kOut && out->port() == p.port) out->BindTopic(p.topic);
    }
  }
  node->SetInstance(spec.instance);
  // A fleet's spacecraft node reads its own spacecraft's instances only (docs/scenario.md).
  if (!spec.spacecraft.empty()) {
    for (const auto& in : node->inputs()) in->ReadOnlySpacecraft(spec.spacecraft_id);
  }
  return node;
}

std::vector<std::unique_ptr<runtime::Node>> MakeAllNodes(const Scenario& scenario) {
  std::vector<std::unique_ptr<runtime::Node>> out;
  for (const auto& spec : scenario.nodes) out.push_back(MakeNode(spec, scenario));
  return out;
}

std::vector<std::unique_ptr<runtime::Node>> MakeNodes(const Scenario& scenario, const std::set<std::string>& names) {
  std::vector<std::unique_ptr<runtime::Node>> out;
  for (const auto& spec : scenario.nodes) {
    if (names.count(spec.name)) out.push_back(MakeNode(spec, scenario));
  }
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

namespace {
void CheckStructure(const Scenario& scenario, const std::vector<runtime::NodeDeclaration>& declared) {
  std::map<std::string, std::string> exe_of_process;
  std::map<std::string, std::string> spacecraft_of_fsw_process;
  std::map<std::string, std::pair<std::string, std::string>> type_of_topic;   // topic -> (type, "node.port")
  for (size_t i = 0; i < scenario.nodes.size(); ++i) {
    const NodeSpec& spec = scenario.nodes[i];
    // One type per topic, whatever the wiring.
    for (const auto& p : declared[i].ports) {
      const std::string type = p.ops->type_name;
      auto [at, fresh] = type_of_topic.emplace(p.topic, std::make_pair(type, spec.name + "." + p.port));
      if (!fresh && at->second.first != type) {
        ConfigReader(spec.config, spec.path, scenario.file)
            .Fail("wiring", "port '" + p.port + "' (" + type + ") is on topic " + p.topic + ", which port '" +
                                at->second.second + "' uses with type " + at->second.first + ": one type per topic");
      }
    }
    const std::string exe = ExecutableForKind(spec.kind);
    if (scenario.fleet() && spec.spacecraft.empty() && spec.kind != "observer" && spec.kind != "ground_station" &&
        spec.kind != "contact_evaluator") {
      ConfigReader(spec.config, spec.path, scenario.file)
          .Fail("kind", "= '" + spec.kind + "' is a spacecraft's node: list it under one spacecraft's `nodes:` (a fleet's "
                        "shared nodes are the ground station, the contact evaluator and observers)");
    }
    if (scenario.fleet() && !spec.spacecraft.empty() && (spec.kind == "ground_station" || spec.kind == "contact_evaluator")) {
      ConfigReader(spec.config, spec.path, scenario.file)
          .Fail("kind", "= '" + spec.kind + "' serves the whole fleet: list it under the top-level `nodes:`, not under "
                        "spacecraft '" + spec.spacecraft + "'");
    }
    // Every spacecraft's flight software in a process of its own.
    if (exe == "satsim-fsw" && !spec.spacecraft.empty()) {
      auto [at, fresh] = spacecraft_of_fsw_process.emplace(spec.process, spec.spacecraft);
      if (!fresh && at->second != spec.spacecraft) {
        ConfigReader(spec.config, spec.path, scenario.file)
            .Fail("process", "= '" + spec.process + "' hosts flight software of spacecraft '" + at->second + "' and '" +
                                 spec.spacecraft + "': each spacecraft's flight software runs in a process of its own");
      }
    }
    auto [it, inserted] = exe_of_process.emplace(spec.process, exe);
    if (!inserted && it->second != exe) {
      ConfigReader(spec.config, spec.path, scenario.file)
          .Fail("process", "= '" + spec.process + "' mixes node kinds of " + it->second + " and " + exe +
                               ": a process hosts the nodes of one executable");
    }
  }
}
}  // namespace

std::vector<runtime::NodeDeclaration> ValidateWiring(const Scenario& scenario) {
  std::vector<runtime::NodeDeclaration> declared = DeclareAllNodes(scenario);
  CheckStructure(scenario, declared);
  return declared;
}

void ValidateScenario(const Scenario& scenario) {
  ValidateWiring(scenario);
  for (const auto& spec : scenario.nodes) {
    // Each node's own fields and ranges; an external node's fields are its program's (satsim builds it never).
    if (!spec.external) MakeNode(spec, scenario);
  }
}

}  // namespace satsim::nodes
