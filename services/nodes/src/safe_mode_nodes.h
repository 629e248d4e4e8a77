// Paper 000: the safe-mode FSW node and the truth-side evaluator of its results.
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {

std::unique_ptr<runtime::Node> MakeSafeModeNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
std::unique_ptr<runtime::Node> MakeSafeModeEvaluatorNode(const runtime::NodeSpec& spec,
                                                         const runtime::Scenario& scenario);

}  // namespace satsim::nodes
