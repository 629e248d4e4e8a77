// The magnetometer emulator node: wraps devices::Magnetometer.
//
// Ports of kind `magnetometer` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   environment     in   satsim/plant/environment      Environment              every step
//   failure         in   satsim/dev/failure            DeviceFailureCommand     on command
//   failure_status  out  satsim/dev/failure/status     DeviceFailureStatus      on each health change
//   meas            out  satsim/dev/magnetometer/meas  MagnetometerMeasurement  `rate_hz` (1 Hz in paper 000)
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {
std::unique_ptr<runtime::Node> MakeMagnetometerNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& MagnetometerPorts();   // the kind's port table (above)
}
