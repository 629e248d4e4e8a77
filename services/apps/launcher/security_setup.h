// The launcher's side of DDS Security (docs/security.md): `satsim security init`, and the check of a
// security folder against a scenario before a secured run starts any process.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "satsim/runtime/scenario.h"

namespace satsim::launcher {

// `satsim security init DIR --scenario S...`: CAs, identities and permissions for the scenarios' roles.
// Prints what it made; returns the exit code.
int SecurityInit(const std::string& dir, const std::vector<std::string>& scenario_paths);

// Every identity the run needs (each process; the recorder's when `record`) loads and verifies, and its
// permissions allow what the scenario declares. Throws std::runtime_error naming the file and the topic.
// A run that discovers through a server (`discovery_server`: server discovery, docker mode) is refused:
// Fast DDS 2.9 cannot secure it (docs/security.md). `console`: the live console's identity is needed too.
// Returns role -> certificate subject.
std::map<std::string, std::string> CheckSecurityDir(const runtime::Scenario& sc, const std::string& dir, bool record,
                                                    bool discovery_server, bool console = false);

}  // namespace satsim::launcher
