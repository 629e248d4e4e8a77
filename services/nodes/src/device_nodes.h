// Emulated device nodes (docs/hardware.md gives each one's topics, rates, units and frames).
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {

std::unique_ptr<runtime::Node> MakeGnssNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
std::unique_ptr<runtime::Node> MakeAttitudeSensorNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
std::unique_ptr<runtime::Node> MakeMagnetorquerNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
std::unique_ptr<runtime::Node> MakeCmgNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
std::unique_ptr<runtime::Node> MakeSolarArrayDriveNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
std::unique_ptr<runtime::Node> MakeThrusterNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);

}  // namespace satsim::nodes

namespace satsim::nodes {
std::unique_ptr<runtime::Node> MakeMagnetometerBridgeNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
}  // namespace satsim::nodes
