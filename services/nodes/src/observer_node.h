// An observer (docs/hardware.md): a program outside satsim that reads topics of the run as a node of it, so
// that the run waits for it (discovery, READY, a step-done per step) and it misses nothing. It is always
// `external: true`: satsim declares it and never builds it.
// Ports of kind `observer`: one input per topic of its `inputs` list (the port is named as the topic, with the
// topic table's type and QoS kind); none is fixed by the kind. It runs at every step.
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {

runtime::NodeDeclaration DeclareObserverNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
// Always throws (ScenarioError naming the node): satsim cannot run an observer.
std::unique_ptr<runtime::Node> MakeObserverNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);

}  // namespace satsim::nodes
