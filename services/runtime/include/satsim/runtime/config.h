// Validated reading of YAML configuration. Every error names the file, line, column, the field's
// full path and the allowed range, e.g.
//   scenarios/tumble.yaml:14:5: nodes[1].noise_sigma_nT = -3 is out of range [0, 1e+06]
// Finish() rejects keys that were never read (typos), listing the allowed ones.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace satsim::runtime {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ConfigReader {
 public:
  ConfigReader(YAML::Node node, std::string path, std::string file);

  bool Has(const std::string& key) const;
  double Number(const std::string& key, double min, double max) const;
  double Number(const std::string& key, double min, double max, double fallback) const;
  int64_t Integer(const std::string& key, int64_t min, int64_t max) const;
  int64_t Integer(const std::string& key, int64_t min, int64_t max, int64_t fallback) const;
  bool Bool(const std::string& key, bool fallback) const;
  std::string String(const std::string& key) const;
  std::string String(const std::string& key, const std::string& fallback) const;
  std::string Choice(const std::string& key, const std::vector<std::string>& allowed, const std::string& fallback) const;
  Eigen::Vector3d Vector3(const std::string& key, double min, double max) const;
  Eigen::Vector3d Vector3(const std::string& key, double min, double max, const Eigen::Vector3d& fallback) const;
  std::vector<double> Numbers(const std::string& key, size_t n, double min, double max) const;
  std::vector<std::string> Strings(const std::string& key) const;   // an optional list of strings ({} when absent)
  ConfigReader Child(const std::string& key) const;   // a required mapping
  ConfigReader OptionalChild(const std::string& key) const;   // an empty mapping when absent
  std::vector<ConfigReader> Sequence(const std::string& key) const;   // a required sequence of mappings

  // Throws for any key of this mapping that no accessor asked for.
  void Finish() const;
  [[noreturn]] void Fail(const std::string& key, const std::string& message) const;

  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  const YAML::Node& node() const { return node_; }

 private:
  YAML::Node Get(const std::string& key) const;
  std::string Where(const YAML::Node& n) const;
  std::string FieldPath(const std::string& key) const;
  YAML::Node node_;
  std::string path_, file_;
  mutable std::set<std::string> used_;
};

}  // namespace satsim::runtime
