// The DDS Security roles of a scenario (docs/security.md): what each identity may write and read, derived
// from the nodes' declared ports (registry.h), never listed by hand.
#pragma once

#include <vector>

#include "satsim/runtime/scenario.h"
#include "satsim/security/documents.h"

namespace satsim::nodes {

// One role per scenario process (its nodes' outputs, its step_done topic, the clock's step_begin, its
// recording tap; its nodes' inputs and the clock topics it follows), plus:
//   recorder  reads every topic of the run, writes only the recorder's READY;
//   operator  writes the telecommand and ground-uplink topics, reads every topic;
//   observer  reads every topic, writes nothing.
// Throws ScenarioError for a scenario whose wiring does not validate.
std::vector<security::RoleTopics> SecurityRoles(const runtime::Scenario& scenario);

}  // namespace satsim::nodes
