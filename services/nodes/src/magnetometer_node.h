// The magnetometer emulator node: wraps devices::Magnetometer.
//   inputs : satsim/plant/environment (Environment: b_B, the true field in body axes)
//   outputs: satsim/dev/magnetometer/meas (MagnetometerMeasurement), at rate_hz
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {
std::unique_ptr<runtime::Node> MakeMagnetometerNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
}
