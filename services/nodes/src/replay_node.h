// Node kind `replay`: a recording standing in for recorded nodes (replay_node.cc, docs/recording.md).
//
// Ports of kind `replay`: one output per recorded topic it stands in for (the port is named as the topic,
// with the recording's type and QoS kind); none is fixed by the kind.
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {

std::unique_ptr<runtime::Node> MakeReplayNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);

}  // namespace satsim::nodes
