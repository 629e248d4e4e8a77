// The plan file of `satsim-ground plan` / `uplink` (docs/ground.md), read as untrusted input: every field
// of every telecommand has the exact JSON type and range of the on-board frame (link/telecommand_frame.h,
// idl/satsim.idl), or the whole plan is refused with the telecommand's index and the field named:
//   telecommands[1].sequence_number = -1: must be an integer in 1..4294967295
// Nothing is converted silently (no -1 -> 4294967295, 1.9 -> 1, 2^32 -> 0).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "satsim/link/telecommand_frame.h"

namespace satsim::ground {

class PlanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The IDL's bound on a telecommand's arguments (sequence<double, 16>).
constexpr size_t kMaxTelecommandArgs = 16;
// At most this many telecommands in one plan (an on-board queue holds at most 10,000).
constexpr size_t kMaxPlanTelecommands = 10000;

struct PlanFile {
  std::string scenario_file;   // "" if the plan names none
  std::string spacecraft;      // a fleet's spacecraft the plan is for ("" for a single spacecraft's scenario)
  std::vector<link::TcFrame> telecommands;
};

// Parses and checks a plan's text (`what` names it in errors: the file's path). Throws PlanError.
PlanFile ReadPlan(const std::string& text, const std::string& what);

}  // namespace satsim::ground
