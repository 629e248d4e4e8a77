// Paper 001: the CMG slew FSW node and the truth-side evaluator of the slew.
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {

std::unique_ptr<runtime::Node> MakeCmgSlewNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
std::unique_ptr<runtime::Node> MakeCmgSlewEvaluatorNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);

}  // namespace satsim::nodes
