// The monitoring flight software node: wraps fsw::FieldMonitor.
//   inputs : satsim/dev/magnetometer/meas (MagnetometerMeasurement)
//   outputs: satsim/fsw/status (FswStatus), every period_s
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {
std::unique_ptr<runtime::Node> MakeFswMonitorNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
}
