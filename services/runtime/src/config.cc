#include "satsim/runtime/config.h"

#include <cmath>
#include <sstream>

namespace satsim::runtime {
namespace {
std::string Fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

ConfigReader::ConfigReader(YAML::Node node, std::string path, std::string file)
    : node_(std::move(node)), path_(std::move(path)), file_(std::move(file)) {
  if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap()) {
    throw ScenarioError(Where(node_) + path_ + " must be a mapping (key: value lines)");
  }
}

std::string ConfigReader::Where(const YAML::Node& n) const {
  const YAML::Mark m = n.Mark();
  if (m.line < 0) return file_ + ": ";
  return file_ + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": ";
}

std::string ConfigReader::FieldPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void ConfigReader::Fail(const std::string& key, const std::string& message) const {
  YAML::Node n = node_.IsMap() && node_[key] ? node_[key] : node_;
  throw ScenarioError(Where(n) + FieldPath(key) + " " + message);
}

bool ConfigReader::Has(const std::string& key) const {
  used_.insert(key);
  return node_.IsMap() && node_[key] && !node_[key].IsNull();
}

YAML::Node ConfigReader::Get(const std::string& key) const {
  used_.insert(key);
  if (!node_.IsMap() || !node_[key] || node_[key].IsNull()) {
    throw ScenarioError(Where(node_) + FieldPath(key) + " is required but missing");
  }
  return node_[key];
}

double ConfigReader::Number(const std::string& key, double min, double max) const {
  const YAML::Node n = Get(key);
  double v;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw ScenarioError(Where(n) + FieldPath(key) + " = '" + n.Scalar() + "' is not a number");
  }
  if (!std::isfinite(v) || v < min || v > max) {
    throw ScenarioError(Where(n) + FieldPath(key) + " = " + Fmt(v) + " is out of range [" + Fmt(min) + ", " +
                        Fmt(max) + "]");
  }
  return v;
}

double ConfigReader::Number(const std::string& key, double min, double max, double fallback) const {
  return Has(key) ? Number(key, min, max) : fallback;
}

int64_t ConfigReader::Integer(const std::string& key, int64_t min, int64_t max) const {
  const YAML::Node n = Get(key);
  int64_t v;
  try {
    v = n.as<int64_t>();
  } catch (const YAML::Exception&) {
    throw ScenarioError(Where(n) + FieldPath(key) + " = '" + n.Scalar() + "' is not an integer");
  }
  if (v < min || v > max) {
    throw ScenarioError(Where(n) + FieldPath(key) + " = " + std::to_string(v) + " is out of range [" +
                        std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return v;
}

int64_t ConfigReader::Integer(const std::string& key, int64_t min, int64_t max, int64_t fallback) const {
  return Has(key) ? Integer(key, min, max) : fallback;
}

bool ConfigReader::Bool(const std::string& key, bool fallback) const {
  if (!Has(key)) return fallback;
  const YAML::Node n = Get(key);
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    throw ScenarioError(Where(n) + FieldPath(key) + " = '" + n.Scalar() + "' is not true or false");
  }
}

std::string ConfigReader::String(const std::string& key) const {
  const YAML::Node n = Get(key);
  if (!n.IsScalar()) throw ScenarioError(Where(n) + FieldPath(key) + " must be a single value");
  return n.Scalar();
}

std::string ConfigReader::String(const std::string& key, const std::string& fallback) const {
  return Has(key) ? String(key) : fallback;
}

std::string ConfigReader::Choice(const std::string& key, const std::vector<std::string>& allowed,
                                 const std::string& fallback) const {
  const std::string v = String(key, fallback);
  for (const auto& a : allowed) {
    if (a == v) return v;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  Fail(key, "= '" + v + "' is not one of: " + list);
}

std::vector<double> ConfigReader::Numbers(const std::string& key, size_t n, double min, double max) const {
  const YAML::Node node = Get(key);
  if (!node.IsSequence() || node.size() != n) {
    throw ScenarioError(Where(node) + FieldPath(key) + " must be a list of " + std::to_string(n) + " numbers");
  }
  std::vector<double> out;
  for (size_t i = 0; i < n; ++i) {
    double v;
    try {
      v = node[i].as<double>();
    } catch (const YAML::Exception&) {
      throw ScenarioError(Where(node[i]) + FieldPath(key) + "[" + std::to_string(i) + "] is not a number");
    }
    if (!std::isfinite(v) || v < min || v > max) {
      throw ScenarioError(Where(node[i]) + FieldPath(key) + "[" + std::to_string(i) + "] = " + Fmt(v) +
                          " is out of range [" + Fmt(min) + ", " + Fmt(max) + "]");
    }
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> ConfigReader::Strings(const std::string& key) const {
  if (!Has(key)) return {};
  const YAML::Node node = Get(key);
  if (!node.IsSequence()) throw ScenarioError(Where(node) + FieldPath(key) + " must be a list of strings");
  std::vector<std::string> out;
  for (size_t i = 0; i < node.size(); ++i) {
    if (!node[i].IsScalar()) {
      throw ScenarioError(Where(node[i]) + FieldPath(key) + "[" + std::to_string(i) + "] is not a string");
    }
    out.push_back(node[i].as<std::string>());
  }
  return out;
}

Eigen::Vector3d ConfigReader::Vector3(const std::string& key, double min, double max) const {
  const auto v = Numbers(key, 3, min, max);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Eigen::Vector3d ConfigReader::Vector3(const std::string& key, double min, double max,
                                      const Eigen::Vector3d& fallback) const {
  return Has(key) ? Vector3(key, min, max) : fallback;
}

ConfigReader ConfigReader::Child(const std::string& key) const {
  const YAML::Node n = Get(key);
  if (!n.IsMap()) throw ScenarioError(Where(n) + FieldPath(key) + " must be a mapping");
  return ConfigReader(n, FieldPath(key), file_);
}

ConfigReader ConfigReader::OptionalChild(const std::string& key) const {
  if (!Has(key)) return ConfigReader(YAML::Node(YAML::NodeType::Map), FieldPath(key), file_);
  return Child(key);
}

std::vector<ConfigReader> ConfigReader::Sequence(const std::string& key) const {
  const YAML::Node n = Get(key);
  if (!n.IsSequence() || n.size() == 0) {
    throw ScenarioError(Where(n) + FieldPath(key) + " must be a non-empty list");
  }
  std::vector<ConfigReader> out;
  for (size_t i = 0; i < n.size(); ++i) {
    out.emplace_back(n[i], FieldPath(key) + "[" + std::to_string(i) + "]", file_);
  }
  return out;
}

void ConfigReader::Finish() const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.Scalar();
    if (!used_.count(k)) {
      std::string allowed;
      for (const auto& u : used_) allowed += (allowed.empty() ? "" : ", ") + u;
      throw ScenarioError(Where(kv.first) + FieldPath(k) + " is not a known field (known here: " + allowed + ")");
    }
  }
}

}  // namespace satsim::runtime
