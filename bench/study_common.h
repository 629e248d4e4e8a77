// Shared by the study programs: edit a scenario's YAML, run it in-process, summarize numbers.
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "satsim/nodes/registry.h"
#include "satsim/runtime/host.h"
#include "satsim/runtime/inprocess_bus.h"

namespace satsim::study {

inline YAML::Node NodeNamed(YAML::Node root, const std::string& name) {
  for (auto n : root["nodes"]) {
    if (n["name"].as<std::string>() == name) return n;
  }
  throw std::runtime_error("no node " + name);
}

// Writes DIR/scenario.yaml and runs it wired in this process; returns every node's metrics.
inline nlohmann::json RunInProcess(const YAML::Node& root, const std::string& dir, bool* ok, std::string* error) {
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/scenario.yaml";
  {
    YAML::Emitter e;
    e << root;
    std::ofstream(path) << e.c_str() << "\n";
  }
  const runtime::Scenario sc = runtime::LoadScenario(path);
  runtime::InProcessBus bus;
  std::set<std::string> all;
  for (const auto& n : sc.nodes) all.insert(n.name);
  runtime::Host host(sc, nodes::MakeAllNodes(sc), all, bus, {"study", ""});
  *ok = host.Run() == 0;
  *error = host.abort_reason();
  nlohmann::json m;
  for (const auto& [name, rep] : host.reports()) {
    for (auto& [k, v] : rep.metrics.items()) m[k] = v;
  }
  return m;
}

inline double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double idx = p * (v.size() - 1);
  const size_t i = static_cast<size_t>(idx);
  return i + 1 < v.size() ? v[i] + (idx - i) * (v[i + 1] - v[i]) : v[i];
}

}  // namespace satsim::study
