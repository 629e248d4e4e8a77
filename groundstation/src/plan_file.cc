#include "satsim/ground/plan_file.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <limits>

#include "satsim/link/telecommand_dictionary.h"

namespace satsim::ground {

namespace {

using Json = nlohmann::json;

std::string Shown(const Json& v) {
  std::string s = v.dump();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

// An integer field: a JSON integer (not 1.9, not "3", not 1e10 given as a float) within [min, max].
template <typename T>
T Integer(const Json& tc, const std::string& at, const char* field, T min, T max) {
  const std::string name = at + "." + field;
  if (!tc.contains(field)) throw PlanError(name + " is missing");
  const Json& v = tc.at(field);
  const std::string range = std::to_string(min) + ".." + std::to_string(max);
  if (v.is_number_unsigned()) {
    const uint64_t u = v.get<uint64_t>();
    if (u > static_cast<uint64_t>(max) || (min > 0 && u < static_cast<uint64_t>(min))) {
      throw PlanError(name + " = " + Shown(v) + ": must be an integer in " + range);
    }
    return static_cast<T>(u);
  }
  if (v.is_number_integer()) {
    const int64_t i = v.get<int64_t>();
    if (i < static_cast<int64_t>(min) || (i >= 0 && static_cast<uint64_t>(i) > static_cast<uint64_t>(max))) {
      throw PlanError(name + " = " + Shown(v) + ": must be an integer in " + range);
    }
    return static_cast<T>(i);
  }
  throw PlanError(name + " = " + Shown(v) + ": must be an integer in " + range);
}

}  // namespace

PlanFile ReadPlan(const std::string& text, const std::string& what) {
  Json plan;
  try {
    plan = Json::parse(text);
  } catch (const std::exception& e) {
    throw PlanError(what + ": not a plan (JSON): " + e.what());
  }
  if (!plan.is_object()) throw PlanError(what + ": a plan is a JSON object");
  PlanFile out;
  if (plan.contains("scenario_file")) {
    if (!plan["scenario_file"].is_string()) throw PlanError(what + ": scenario_file must be a string");
    out.scenario_file = plan["scenario_file"].get<std::string>();
  }
  if (plan.contains("spacecraft")) {
    if (!plan["spacecraft"].is_string()) throw PlanError(what + ": spacecraft must be a string (a fleet's spacecraft name)");
    out.spacecraft = plan["spacecraft"].get<std::string>();
  }
  if (!plan.contains("telecommands") || !plan["telecommands"].is_array()) {
    throw PlanError(what + ": no telecommands array");
  }
  const Json& list = plan["telecommands"];
  if (list.size() > kMaxPlanTelecommands) {
    throw PlanError(what + ": " + std::to_string(list.size()) + " telecommands, at most " +
                    std::to_string(kMaxPlanTelecommands));
  }
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string at = what + ": telecommands[" + std::to_string(i) + "]";
    const Json& t = list[i];
    if (!t.is_object()) throw PlanError(at + " = " + Shown(t) + ": must be an object");
    link::TcFrame f;
    f.sequence_number = Integer<uint32_t>(t, at, "sequence_number", 1, std::numeric_limits<uint32_t>::max());
    f.command = Integer<int32_t>(t, at, "command_id", 0, static_cast<int32_t>(link::TelecommandDictionary().size()) - 1);
    f.exec_time_ns = Integer<int64_t>(t, at, "exec_time_ns", 0, std::numeric_limits<int64_t>::max());
    f.crc32 = Integer<uint32_t>(t, at, "crc32", 0, std::numeric_limits<uint32_t>::max());
    if (!t.contains("args")) throw PlanError(at + ".args is missing");
    const Json& args = t["args"];
    if (!args.is_array()) throw PlanError(at + ".args = " + Shown(args) + ": must be a list of finite numbers");
    if (args.size() > kMaxTelecommandArgs) {
      throw PlanError(at + ".args has " + std::to_string(args.size()) + " values, at most " +
                      std::to_string(kMaxTelecommandArgs));
    }
    for (size_t k = 0; k < args.size(); ++k) {
      if (!args[k].is_number() || !std::isfinite(args[k].get<double>())) {
        throw PlanError(at + ".args[" + std::to_string(k) + "] = " + Shown(args[k]) + ": must be a finite number");
      }
      f.args.push_back(args[k].get<double>());
    }
    // A name, when given, must be the id's (a plan edited by hand says one thing and means another otherwise).
    if (t.contains("command")) {
      if (!t["command"].is_string() || t["command"].get<std::string>() != link::TcName(f.command)) {
        throw PlanError(at + ".command = " + Shown(t["command"]) + " does not match command_id " +
                        std::to_string(f.command) + " (" + link::TcName(f.command) + ")");
      }
    }
    out.telecommands.push_back(std::move(f));
  }
  return out;
}

}  // namespace satsim::ground
