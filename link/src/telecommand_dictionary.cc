#include "satsim/link/telecommand_dictionary.h"

#include <cmath>
#include <cstdio>

namespace satsim::link {

namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string Label(size_t i, const TcArgument& a) { return "args[" + std::to_string(i) + "] (" + a.name + ")"; }

std::string UnitQuaternionFirst(const TcFrame& f) {
  const double n = std::sqrt(f.args[0] * f.args[0] + f.args[1] * f.args[1] + f.args[2] * f.args[2] + f.args[3] * f.args[3]);
  return std::abs(n - 1) > 1e-6 ? "args[0..3] (q_NB) has norm " + Num(n) + ", not 1 within 1e-6" : "";
}

}  // namespace

const std::vector<TcDefinition>& TelecommandDictionary() {
  static const std::vector<TcDefinition> all = {
      {TcCommand::kNoop, "NOOP", {}, "does nothing (link check)"},
      {TcCommand::kSetMode, "SET_MODE", {{"mode", "", true, 0, 255}}, "FSW mode (FswMode; the FSW allows 0..max_mode)"},
      {TcCommand::kSetAttitude,
       "SET_ATTITUDE",
       {{"q_NB.w", "", false, -1, 1}, {"q_NB.x", "", false, -1, 1}, {"q_NB.y", "", false, -1, 1},
        {"q_NB.z", "", false, -1, 1}, {"slew time", "s", false, 0, 3600}},
       "target attitude q_NB (scalar first, unit within 1e-6) reached in the slew time", &UnitQuaternionFirst},
      {TcCommand::kBurnAttitude,
       "BURN_ATTITUDE",
       {{"axis", "", true, 1, 4, false, {1, 2, 3, 4}, "1 (+Y), 2 (-Y), 3 (+Z) or 4 (-Z)"}},
       "the correction attitude: body X at the Earth's centre, the coded axis along the transversal"},
      {TcCommand::kThrusterOn,
       "THRUSTER_ON",
       {{"duration", "s", false, 0, 86400, true}, {"sign", "", true, -1, 1, false, {1, -1}, "+1 or -1"}},
       "the thruster along sign x (the burn axis) fires for the duration (the FSW allows up to max_burn_s)"},
      {TcCommand::kThrusterOff, "THRUSTER_OFF", {}, "closes every thruster valve"},
      {TcCommand::kDeviceFailure,
       "DEVICE_FAILURE",
       {{"device", "", true, 0, 15}, {"health", "", true, 0, 5}},
       "sets a device's health (DeviceHealth) by its index"},
  };
  return all;
}

const TcDefinition* FindTelecommand(int32_t command) {
  for (const auto& d : TelecommandDictionary()) {
    if (static_cast<int32_t>(d.command) == command) return &d;
  }
  return nullptr;
}

std::string OutOfRange(const TcFrame& f, size_t i, double lo, double hi) {
  const TcDefinition* d = FindTelecommand(f.command);
  if (!d || i >= d->args.size() || i >= f.args.size()) return "args[" + std::to_string(i) + "] is out of range";
  const TcArgument& a = d->args[i];
  const std::string unit = *a.unit ? std::string(" ") + a.unit : "";
  if (a.integer) {
    return Label(i, a) + " = " + Num(f.args[i]) + " is not an integer in [" + Num(lo) + ", " + Num(hi) + "]";
  }
  return Label(i, a) + " = " + Num(f.args[i]) + unit + " is out of " + (a.min_open ? "(" : "[") + Num(lo) + ", " +
         Num(hi) + "]";
}

std::string CheckArguments(const TcFrame& f) {
  const TcDefinition* d = FindTelecommand(f.command);
  if (!d) return "command = " + std::to_string(f.command) + " is not a known telecommand (0.." +
                 std::to_string(TelecommandDictionary().size() - 1) + ")";
  if (f.args.size() != d->args.size()) {
    return std::string("args of ") + d->name + ": " + std::to_string(f.args.size()) + " given, " +
           std::to_string(d->args.size()) + " expected";
  }
  for (size_t i = 0; i < f.args.size(); ++i) {
    if (!std::isfinite(f.args[i])) return "args[" + std::to_string(i) + "] is not finite";
  }
  for (size_t i = 0; i < f.args.size(); ++i) {
    const TcArgument& a = d->args[i];
    const double v = f.args[i];
    if (!a.choices.empty()) {
      bool found = false;
      for (double c : a.choices) found = found || v == c;
      if (!found) return Label(i, a) + " = " + Num(v) + " is not " + a.choices_text;
      continue;
    }
    const bool below = a.min_open ? !(v > a.min) : v < a.min;
    if (below || v > a.max || (a.integer && v != std::floor(v))) return OutOfRange(f, i, a.min, a.max);
  }
  return d->rule ? d->rule(f) : "";
}

int BurnAxisCode(const std::string& axis) {
  for (int c = 1; c <= 4; ++c) {
    if (axis == BurnAxisName(c)) return c;
  }
  return 0;
}

const char* BurnAxisName(int code) {
  switch (code) {
    case 1: return "+Y";
    case 2: return "-Y";
    case 3: return "+Z";
    case 4: return "-Z";
    default: return nullptr;
  }
}

}  // namespace satsim::link
