#include "satsim/runtime/scenario.h"

#include <filesystem>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <tuple>

#include "satsim/astro/epoch.h"

namespace satsim::runtime {
namespace {

bool ValidName(const std::string& n) {
  if (n.empty() || n.size() > 31) return false;
  return std::all_of(n.begin(), n.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

// YAML keeps every key of a mapping, and a look-up finds the first: a second `duration_s:` would be
// silently ignored. Refused, naming both lines.
void RefuseDuplicateKeys(const YAML::Node& n, const std::string& path, int depth = 0) {
  if (depth > 64) throw ScenarioError(path + ": nested deeper than 64 levels");
  if (n.IsMap()) {
    std::map<std::string, int> seen;   // key -> its line (1-based)
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : "(a non-scalar key)";
      const int line = it->first.Mark().line + 1;
      auto [at, fresh] = seen.emplace(key, line);
      if (!fresh) {
        throw ScenarioError(path + ":" + std::to_string(line) + ": duplicate key '" + key + "' (first at line " +
                            std::to_string(at->second) + ")");
      }
      RefuseDuplicateKeys(it->second, path, depth + 1);
    }
  } else if (n.IsSequence()) {
    for (const auto& e : n) RefuseDuplicateKeys(e, path, depth + 1);
  }
}


// One node's common fields. `prefix` ("sat2_") names a spacecraft's node; `spacecraft` is its spacecraft's name.
NodeSpec ReadNodeSpec(const ConfigReader& n, const std::string& prefix, const std::string& spacecraft) {
  NodeSpec spec;
  spec.config = n.node();
  const std::string own = n.String("name");
  if (!ValidName(own)) n.Fail("name", "= '" + own + "' must be 1..31 characters of [a-z0-9_-]");
  spec.name = prefix + own;
  if (!ValidName(spec.name)) {
    n.Fail("name", "= '" + own + "' makes the node name '" + spec.name + "', longer than 31 characters");
  }
  spec.spacecraft = spacecraft;
  spec.path = spacecraft.empty() ? "nodes." + own : "spacecraft." + spacecraft + ".nodes." + own;
  spec.kind = n.String("kind");
  spec.process = n.String("process", spec.name);
  if (!ValidName(spec.process)) n.Fail("process", "= '" + spec.process + "' must be 1..31 characters of [a-z0-9_-]");
  spec.lookahead = n.Bool("lookahead", false);
  spec.on_loss = n.Choice("on_loss", {"halt", "continue"}, "halt") == "continue" ? LossPolicy::kContinue
                                                                                 : LossPolicy::kHalt;
  spec.instance = static_cast<uint16_t>(n.Integer("instance", 1, 255, 1));
  spec.external = n.Bool("external", false);
  if (spec.kind == "plant") {
    if (spec.lookahead) n.Fail("lookahead", "cannot be set on the plant: it owns time");
    if (spec.on_loss == LossPolicy::kContinue) n.Fail("on_loss", "cannot be 'continue' for the plant");
  }
  return spec;
}

// `set: {"plant.orbit.true_anomaly_deg": 45, ...}` on a copy of another spacecraft's nodes: each key is a node's
// own name and a path of mapping keys in it; the value replaces (or adds) that field.
void ApplySettings(const ConfigReader& entry, YAML::Node nodes) {
  const YAML::Node set = entry.node()["set"];
  if (!set.IsMap()) entry.Fail("set", "must be a mapping of 'node.field[.field...]' to values");
  for (const auto& kv : set) {
    const std::string key = kv.first.as<std::string>();
    std::vector<std::string> parts;
    for (size_t a = 0, b; a <= key.size(); a = b + 1) {
      b = key.find('.', a);
      if (b == std::string::npos) b = key.size();
      parts.push_back(key.substr(a, b - a));
    }
    if (parts.size() < 2 || std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); })) {
      entry.Fail("set", "key '" + key + "' is not 'node.field[.field...]'");
    }
    YAML::Node target;
    bool found = false;
    for (auto n : nodes) {
      if (!found && n.IsMap() && n["name"] && n["name"].IsScalar() && n["name"].Scalar() == parts[0]) {
        target.reset(n);
        found = true;
      }
    }
    if (!found) entry.Fail("set", "key '" + key + "' names node '" + parts[0] + "', which the copied spacecraft lacks");
    for (size_t i = 1; i + 1 < parts.size(); ++i) {
      YAML::Node next = target[parts[i]];
      if (!next.IsMap()) entry.Fail("set", "key '" + key + "': '" + parts[i] + "' is not a mapping of node '" + parts[0] + "'");
      target.reset(next);
    }
    if (parts.size() == 2 && (parts[1] == "name" || parts[1] == "kind")) {
      entry.Fail("set", "key '" + key + "': a copy keeps its nodes' names and kinds");
    }
    target[parts.back()] = YAML::Clone(kv.second);
  }
}

// The `spacecraft:` list: each entry's name, id and nodes (its own `nodes:` list, or `like:` an earlier entry with
// `set:` changes), expanded into the scenario's nodes in order.
void ReadFleet(const ConfigReader& top, Scenario& s, std::vector<ConfigReader>& readers) {
  const std::vector<ConfigReader> entries = top.Sequence("spacecraft");
  if (entries.empty() || entries.size() > 16) top.Fail("spacecraft", "must list 1..16 spacecraft");
  std::map<std::string, YAML::Node> nodes_of;   // spacecraft -> its (expanded) node list
  std::set<int64_t> ids;
  for (const ConfigReader& e : entries) {
    SpacecraftSpec c;
    c.name = e.String("name");
    if (!ValidName(c.name) || c.name.size() > 12) e.Fail("name", "= '" + c.name + "' must be 1..12 characters of [a-z0-9_-]");
    if (nodes_of.count(c.name)) e.Fail("name", "= '" + c.name + "' is used by another spacecraft");
    const int64_t id = e.Integer("id", 1, 65535);
    if (!ids.insert(id).second) e.Fail("id", "= " + std::to_string(id) + " is another spacecraft's id");
    c.id = static_cast<uint16_t>(id);
    YAML::Node list;
    std::string where = "spacecraft." + c.name;
    if (e.Has("like")) {
      if (e.Has("nodes")) e.Fail("nodes", "and `like:` both given: a spacecraft has its own nodes or copies another's");
      const std::string like = e.String("like");
      auto it = nodes_of.find(like);
      if (it == nodes_of.end()) e.Fail("like", "= '" + like + "' is not an earlier spacecraft of the list");
      list = YAML::Clone(it->second);
      if (e.Has("set")) ApplySettings(e, list);
    } else {
      if (e.Has("set")) e.Fail("set", "needs `like:` (it changes a copy of another spacecraft's nodes)");
      e.Sequence("nodes");   // (a required list of mappings: the error names the field)
      list = e.node()["nodes"];
    }
    e.Finish();
    nodes_of[c.name] = list;
    int plants = 0;
    for (size_t i = 0; i < list.size(); ++i) {
      ConfigReader n(list[i], where + ".nodes[" + std::to_string(i) + "]", s.file);
      if (!list[i].IsMap()) n.Fail("name", "is not a mapping");
      NodeSpec spec = ReadNodeSpec(n, c.name + "_", c.name);
      spec.spacecraft_id = c.id;
      if (spec.kind == "plant") {
        ++plants;
        if (i != 0) n.Fail("kind", "= plant must be the spacecraft's first node: it runs first in every step");
      }
      s.nodes.push_back(std::move(spec));
      readers.push_back(n);
    }
    if (plants != 1) {
      e.Fail(e.Has("like") ? "like" : "nodes", "must give the spacecraft exactly one node of kind 'plant' (found " +
                                                   std::to_string(plants) + ")");
    }
    s.spacecraft.push_back(c);
  }
}

}  // namespace

std::string ScenarioRelativePath(const std::string& scenario_file, const std::string& given, const std::string& what) {
  namespace fs = std::filesystem;
  if (given.empty()) throw ScenarioError(what + " is empty");
  for (char c : given) {
    if (static_cast<unsigned char>(c) < 0x20) throw ScenarioError(what + " = '" + given + "' has a control character");
  }
  if (fs::path(given).is_absolute()) return fs::path(given).lexically_normal().string();
  const fs::path base = fs::weakly_canonical(fs::absolute(scenario_file).parent_path());
  const fs::path p = fs::weakly_canonical(base / given);
  const auto rel = p.lexically_relative(base);
  if (rel.empty() || *rel.begin() == "..") {
    throw ScenarioError(what + " = '" + given + "' leaves the scenario's folder " + base.string() +
                        " (give an absolute path to use a file elsewhere)");
  }
  return p.string();
}

const NodeSpec* Scenario::FindNode(const std::string& n) const {
  for (const auto& s : nodes) {
    if (s.name == n) return &s;
  }
  return nullptr;
}

const SpacecraftSpec* Scenario::FindSpacecraft(const std::string& n) const {
  for (const auto& c : spacecraft) {
    if (c.name == n) return &c;
  }
  return nullptr;
}

const NodeSpec& Scenario::ClockNode() const {
  for (const auto& s : nodes) {
    if (s.kind == "plant") return s;
  }
  if (!nodes.empty() && nodes.front().kind == "replay") return nodes.front();
  throw ScenarioError(file + ": no node of kind 'plant' (the plant owns sim time)");
}

std::vector<std::string> Scenario::Processes() const {
  std::vector<std::string> out;
  for (const auto& s : nodes) {
    if (std::find(out.begin(), out.end(), s.process) == out.end()) out.push_back(s.process);
  }
  return out;
}

bool Scenario::IsExternalProcess(const std::string& process) const {
  for (const auto& s : nodes) {
    if (s.process == process) return s.external;
  }
  return false;
}

bool Scenario::HasExternalNodes() const {
  return std::any_of(nodes.begin(), nodes.end(), [](const NodeSpec& n) { return n.external; });
}

double Scenario::StartupWaitS() const {
  return std::max({20.0, 4 * node_timeout_s, HasExternalNodes() ? external_wait_s : 0.0});
}

Scenario LoadScenario(const std::string& path) {
  Scenario s;
  s.file = path;
  try {
    s.root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ScenarioError(path + ": cannot open the scenario file");
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(path + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                        ": YAML syntax error: " + e.msg);
  }
  if (!s.root.IsMap()) throw ScenarioError(path + ": the scenario must be a YAML mapping");
  RefuseDuplicateKeys(s.root, path);
  ConfigReader top(s.root, "", path);

  ConfigReader sc = top.Child("scenario");
  s.name = sc.String("name");
  s.description = sc.String("description", "");
  s.epoch_utc = sc.String("epoch_utc");
  try {
    astro::Epoch::FromIsoUtc(s.epoch_utc);
  } catch (const std::invalid_argument& e) {
    sc.Fail("epoch_utc", std::string("is not valid: ") + e.what());
  }
  const double duration_s = sc.Number("duration_s", 1e-3, 50.0 * 365.25 * 86400.0);
  s.duration_ns = static_cast<int64_t>(std::llround(duration_s * 1e9));
  s.spacecraft_id = static_cast<uint16_t>(sc.Integer("spacecraft_id", 1, 65535, 1));
  // gnuplot scripts: paths relative to the scenario file's folder and inside it, or absolute.
  const auto read_plots = [&](const std::string& key, std::vector<std::string>& out) {
    if (!sc.Has(key)) return;
    const YAML::Node plots = sc.node()[key];
    if (!plots.IsSequence()) sc.Fail(key, "must be a list of gnuplot script paths");
    if (plots.size() > 32) sc.Fail(key, "names more than 32 scripts");
    for (const auto& p : plots) {
      if (!p.IsScalar()) sc.Fail(key, "must be a list of gnuplot script paths (strings), not " + YAML::Dump(p));
      std::string script;
      try {
        script = ScenarioRelativePath(path, p.Scalar(), key + " entry");
      } catch (const ScenarioError& e) {
        sc.Fail(key, e.what());
      }
      if (!std::filesystem::is_regular_file(script)) sc.Fail(key, "names '" + p.Scalar() + "', which does not exist");
      out.push_back(script);
    }
  };
  read_plots("plots", s.plots);
  read_plots("fleet_plots", s.fleet_plots);
  const bool spacecraft_listed = top.node()["spacecraft"].IsDefined();
  if (!s.fleet_plots.empty() && !spacecraft_listed) sc.Fail("fleet_plots", "needs a `spacecraft:` list (a fleet)");
  sc.Finish();

  ConfigReader rt = top.OptionalChild("runtime");
  s.mode = rt.Choice("mode", {"lockstep", "paced"}, "lockstep") == "paced" ? TimeMode::kPaced : TimeMode::kLockstep;
  s.pace = rt.Number("pace", 1e-3, 1e4, 1.0);
  s.paced_step_s = rt.Number("paced_step_s", 1e-3, 3600.0, 1.0);
  s.node_timeout_s = rt.Number("node_timeout_s", 0.1, 3600.0, 5.0);
  s.external_wait_s = rt.Number("external_wait_s", 1.0, 86400.0, 120.0);
  s.max_speed = rt.Number("max_speed", 0.0, 1e12, 0.0);
  if (s.max_speed > 0 && s.mode == TimeMode::kPaced) {
    rt.Fail("max_speed", "is for lockstep runs; a paced run goes at its `pace`");
  }
  rt.Finish();

  ConfigReader dds = top.OptionalChild("dds");
  // Domains above 100 put Fast DDS ports (7400 + 250 d + ...) into Linux's ephemeral range (32768+),
  // where any socket may already hold them.
  s.dds.domain_id = static_cast<int>(dds.Integer("domain_id", 0, 100, 0));
  s.dds.discovery = dds.Choice("discovery", {"peers", "server"}, "peers");
  s.dds.server_host = dds.String("server_host", "127.0.0.1");
  s.dds.server_port = static_cast<int>(dds.Integer("server_port", 1024, 65535, 11811));
  // DDS Security (docs/security.md): the folder `satsim security init` made, relative to the scenario file.
  if (const std::string sec = dds.String("security_dir", ""); !sec.empty()) {
    try {
      s.dds.security_dir = ScenarioRelativePath(path, sec, "dds.security_dir");
    } catch (const ScenarioError& e) {
      dds.Fail("security_dir", e.what());
    }
  }
  dds.Finish();

  // Nodes: a single spacecraft's `nodes:` list, or a fleet's `spacecraft:` list (each with its own nodes) and the
  // shared nodes under `nodes:`, which run after every spacecraft's (docs/scenario.md, "Several spacecraft").
  std::vector<ConfigReader> node_readers;
  if (top.Has("spacecraft")) {
    if (sc.Has("spacecraft_id")) sc.Fail("spacecraft_id", "is given with a `spacecraft:` list: each spacecraft has its own id");
    ReadFleet(top, s, node_readers);
    if (top.Has("nodes")) {
      for (const ConfigReader& n : top.Sequence("nodes")) {
        NodeSpec spec = ReadNodeSpec(n, "", "");
        spec.spacecraft_id = 0;
        if (spec.kind == "plant") n.Fail("kind", "= plant is not a shared node: each spacecraft has its own plant");
        s.nodes.push_back(std::move(spec));
        node_readers.push_back(n);
      }
    }
  } else {
    for (const ConfigReader& n : top.Sequence("nodes")) {
      NodeSpec spec = ReadNodeSpec(n, "", "");
      spec.spacecraft_id = s.spacecraft_id;
      s.nodes.push_back(std::move(spec));
      node_readers.push_back(n);
    }
  }
  int plants = 0;
  std::set<std::string> names;
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    const NodeSpec& spec = s.nodes[i];
    if (!names.insert(spec.name).second) node_readers[i].Fail("name", "= '" + spec.name + "' is used by another node");
    if (spec.kind == "plant") ++plants;
  }
  // A recording can stand in for the plant: a scenario without one starts with a 'replay' node, which
  // then owns time.
  const bool replayed_plant = plants == 0 && !s.nodes.empty() && s.nodes.front().kind == "replay";
  if (!s.fleet() && plants != 1 && !replayed_plant) {
    top.Fail("nodes", "must contain exactly one node of kind 'plant', or start with a 'replay' node standing in for it"
                      " (found " + std::to_string(plants) + " plants)");
  }
  if (s.nodes.front().kind != "plant" && !replayed_plant) {
    top.Fail("nodes", "must start with the plant: it runs first in every step");
  }
  if (replayed_plant && s.nodes.front().lookahead) top.Fail("nodes", "the first (replay) node owns time: no lookahead");
  // (StepBegin names the active nodes in a bounded list: idl/satsim.idl.)
  if (s.nodes.size() > 60) top.Fail(s.fleet() ? "spacecraft" : "nodes", "has more than 60 nodes in all (found " +
                                                                            std::to_string(s.nodes.size()) + ")");
  // External nodes (docs/hardware.md): never the clock, and a process is either all external or not at all
  // (satsim starts a process or does not).
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    const NodeSpec& spec = s.nodes[i];
    if (i == 0 && spec.external) node_readers[i].Fail("external", "cannot be true for the " + spec.kind + ": it owns time");
    for (size_t j = 0; j < i; ++j) {
      if (s.nodes[j].process == spec.process && s.nodes[j].external != spec.external) {
        node_readers[i].Fail("external", std::string("= ") + (spec.external ? "true" : "false") + " but node '" +
                                             s.nodes[j].name + "' of the same process '" + spec.process + "' is " +
                                             (spec.external ? "not external" : "external") +
                                             " (satsim starts a whole process or none of it)");
      }
    }
  }
  // One unit per (spacecraft, kind, instance).
  std::map<std::tuple<std::string, std::string, int64_t>, std::string> unit_of;
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    const NodeSpec& spec = s.nodes[i];
    if (auto [at, fresh] = unit_of.emplace(std::make_tuple(spec.spacecraft, spec.kind, int64_t{spec.instance}), spec.name);
        !fresh) {
      node_readers[i].Fail("instance", "= " + std::to_string(spec.instance) + ": node '" + at->second + "' is instance " +
                                           std::to_string(spec.instance) + " of kind '" + spec.kind +
                                           "' already (give each unit its own)");
    }
  }
  // Figures and metrics are read by later tools; accept them here.
  top.Has("figures");
  top.Has("metrics");
  top.Finish();
  return s;
}

long ParseIntEnv(const std::string& name, const char* value, long min, long max) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(value, &end, 10);
  if (!*value || *end != '\0' || errno != 0 || v < min || v > max) {
    throw ScenarioError(name + " = '" + value + "': must be an integer in [" + std::to_string(min) + ", " +
                        std::to_string(max) + "]");
  }
  return v;
}

int EffectiveDomainId(const Scenario& s) {
  const char* env = std::getenv("SATSIM_DOMAIN_ID");
  if (!env || !*env) return s.dds.domain_id;
  // (Higher domains use ports in the ephemeral range.)
  return static_cast<int>(ParseIntEnv("SATSIM_DOMAIN_ID", env, 0, 100));
}

}  // namespace satsim::runtime
