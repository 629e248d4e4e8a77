// The monitoring flight software node: wraps fsw::FieldMonitor.
//
// Ports of kind `fsw_monitor` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   magnetometer  in   satsim/dev/magnetometer/meas  MagnetometerMeasurement  `rate_hz` (1 Hz in paper 000)
//   status        out  satsim/fsw/status             FswStatus                FSW period (1 s in tumble)
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {
std::unique_ptr<runtime::Node> MakeFswMonitorNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& FswMonitorPorts();   // the kind's port table (above)
}
