// The telecommand dictionary: every command the spacecraft knows, with its arguments (name, unit, kind
// and range) and its rules. The one source that the flight software (which checks and executes frames),
// the ground station (which builds them) and `satsim-ground uplink` (which reads them from a plan file)
// share; the IDL's TelecommandId enum is checked against it (link_test). docs/ground.md lists it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "satsim/link/telecommand_frame.h"

namespace satsim::link {

struct TcArgument {
  const char* name;          // "duration"
  const char* unit;          // "s", or "" for none
  bool integer = false;      // must be a whole number
  double min = 0, max = 0;   // the range (closed, unless min_open)
  bool min_open = false;     // (min, max]
  std::vector<double> choices = {};   // if not empty: the only values allowed (and `choices_text` says them)
  const char* choices_text = "";
};

struct TcDefinition {
  TcCommand command;
  const char* name;          // "THRUSTER_ON"
  std::vector<TcArgument> args;
  const char* summary;
  // A rule over several arguments, checked once each passes on its own: "" or the reason (SET_ATTITUDE's
  // unit quaternion); nullptr for none.
  std::string (*rule)(const TcFrame&) = nullptr;
};

const std::vector<TcDefinition>& TelecommandDictionary();
// The definition of a command id; nullptr for an unknown id.
const TcDefinition* FindTelecommand(int32_t command);

// The frame's arguments against the dictionary: their count, finiteness, kind, range and the command's own
// rules (SET_ATTITUDE: a unit quaternion). "" if they pass, else the reason naming args[i] and its name.
std::string CheckArguments(const TcFrame& f);
// The reason text for args[i] outside [lo, hi] ((lo, hi] for an argument with min_open), in the
// dictionary's words: what an end with tighter limits (the FSW's configured max burn) says.
std::string OutOfRange(const TcFrame& f, size_t i, double lo, double hi);

// The burn attitude's axis codes (BURN_ATTITUDE args[0]): 1 = +Y, 2 = -Y, 3 = +Z, 4 = -Z along the
// transversal. 0 for an unknown name; nullptr for an unknown code.
int BurnAxisCode(const std::string& axis);
const char* BurnAxisName(int code);

}  // namespace satsim::link
