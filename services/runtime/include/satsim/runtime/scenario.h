// A scenario file (docs/scenario.md): what runs, for how long, on which processes, with what DDS set-up.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "satsim/runtime/config.h"

namespace satsim::runtime {

enum class TimeMode { kLockstep, kPaced };
enum class LossPolicy { kHalt, kContinue };

struct NodeSpec {
  std::string name;      // unique, [a-z0-9_-], at most 31 characters
  std::string kind;      // plant, magnetometer, fsw_monitor, ...
  std::string process;   // the process that hosts it (default: the node's name)
  bool lookahead = false;   // outputs take effect at the next step (runs in parallel with its consumers)
  LossPolicy on_loss = LossPolicy::kHalt;
  uint16_t instance = 1;   // which unit of its kind (1..255; two nodes of one kind on a spacecraft differ)
  // Run by someone else (a driver for a real unit, another vendor's DDS program: docs/hardware.md): satsim
  // does not start its process, waits for it to join the run, and treats it as any other node.
  bool external = false;
  // Several spacecraft (the scenario's `spacecraft:` list, docs/scenario.md): the spacecraft this node belongs
  // to ("" for a node of a single-spacecraft scenario, and for the fleet's shared nodes). A node of a spacecraft
  // reads only its own spacecraft's instances of every topic.
  std::string spacecraft;
  uint16_t spacecraft_id = 1;   // the id its samples carry (a fleet's shared nodes: 0)
  std::string path = "nodes";   // where its mapping is, for messages: "nodes.fsw", "spacecraft.sat2.nodes.fsw"
  YAML::Node config;     // the whole node mapping; the node's factory reads its own fields

  NodeSpec() = default;
  NodeSpec(const NodeSpec&) = default;
  // YAML::Node's assignment writes through to the node it refers to (a vector's insert or copy would
  // rewrite another entry's configuration in the scenario's document): a NodeSpec rebinds its handle.
  NodeSpec& operator=(const NodeSpec& o) {
    if (this == &o) return *this;
    name = o.name;
    kind = o.kind;
    process = o.process;
    lookahead = o.lookahead;
    on_loss = o.on_loss;
    instance = o.instance;
    external = o.external;
    spacecraft = o.spacecraft;
    spacecraft_id = o.spacecraft_id;
    path = o.path;
    config.reset(o.config);
    return *this;
  }
};

struct DdsSettings {
  int domain_id = 0;             // 0..100; SATSIM_DOMAIN_ID overrides it
  std::string discovery = "peers";   // peers | server
  std::string server_host = "127.0.0.1";
  int server_port = 11811;
  // DDS Security (docs/security.md): the folder of `satsim security init` (absolute; in the file, relative
  // to the scenario file), "" for an unsecured run. `satsim run --security DIR` overrides it.
  std::string security_dir;
};

// One spacecraft of a fleet (the scenario's `spacecraft:` list).
struct SpacecraftSpec {
  std::string name;   // [a-z0-9_-], at most 12 characters: its nodes are named "<name>_<node>"
  uint16_t id = 1;    // 1..65535, the key every sample of its nodes carries
};

struct Scenario {
  std::string file;
  std::string name;
  std::string description;
  std::string epoch_utc;
  int64_t duration_ns = 0;
  uint16_t spacecraft_id = 1;   // (a single-spacecraft scenario's; a fleet's are in `spacecraft`)
  std::vector<SpacecraftSpec> spacecraft;   // several spacecraft: in order; empty for a single spacecraft
  TimeMode mode = TimeMode::kLockstep;
  double pace = 1.0;             // paced mode: sim seconds per wall second
  double paced_step_s = 1.0;     // paced mode: the clock's step
  double node_timeout_s = 5.0;   // a node silent this long (wall time) is lost
  // Lockstep: at most this many sim seconds per wall second (0: as fast as the loop goes), so that an operator has
  // the time to act in a run that would be over in seconds. The truth does not depend on it.
  double max_speed = 0.0;
  double external_wait_s = 120.0;   // how long start-up waits for the external nodes' processes to join
  DdsSettings dds;
  std::vector<NodeSpec> nodes;   // in execution order
  // gnuplot scripts (absolute paths) the launcher runs after the run, with gnuplot's `dir` the run's folder (a
  // fleet: each spacecraft's folder DIR/<spacecraft>, once per spacecraft).
  std::vector<std::string> plots;
  // A fleet's figures of all spacecraft: run once with `dir` = DIR and `spacecraft` = "sat1 sat2 ...".
  std::vector<std::string> fleet_plots;
  YAML::Node root;

  const NodeSpec* FindNode(const std::string& name) const;
  bool fleet() const { return !spacecraft.empty(); }
  // The spacecraft of that name (nullptr if none).
  const SpacecraftSpec* FindSpacecraft(const std::string& name) const;
  // The node that owns time: the plant (exactly one per scenario; in a fleet, the first spacecraft's), or
  // the first node when it is a 'replay' of a recording standing in for the plant.
  const NodeSpec& ClockNode() const;
  std::vector<std::string> Processes() const;   // in order of first appearance
  // Whether a process hosts external nodes (all of its nodes are then external; LoadScenario checks it).
  bool IsExternalProcess(const std::string& process) const;
  bool HasExternalNodes() const;
  // How long start-up waits for every process to match and be ready (wall time).
  double StartupWaitS() const;
};

// Loads and validates the top level of a scenario; throws ScenarioError naming file, line and field.
Scenario LoadScenario(const std::string& path);
// The domain id in force: SATSIM_DOMAIN_ID when set (validated), else the scenario's.
int EffectiveDomainId(const Scenario& s);
// A file a scenario names (a plot script, a recording to replay): relative to the scenario file's folder
// and inside it, or absolute (an explicit choice). ScenarioError naming `what` otherwise.
std::string ScenarioRelativePath(const std::string& scenario_file, const std::string& given, const std::string& what);
// An environment variable's (or option's) integer value, strictly: the whole text a decimal integer in
// [min, max]; ScenarioError naming it and the range otherwise.
long ParseIntEnv(const std::string& name, const char* value, long min, long max);

}  // namespace satsim::runtime
