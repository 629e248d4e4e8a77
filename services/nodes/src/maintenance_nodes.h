// Paper 002's orbit maintenance in the loop: the orbit FSW (telecommands, burns), the ground station
// (planner, uplink, relay of an operator's telecommands) and the truth-side evaluator.
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {

std::unique_ptr<runtime::Node> MakeOrbitFswNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
std::unique_ptr<runtime::Node> MakeGroundStationNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
std::unique_ptr<runtime::Node> MakeMaintenanceEvaluatorNode(const runtime::NodeSpec& spec,
                                                            const runtime::Scenario& scenario);

}  // namespace satsim::nodes
