// Paper 001: the CMG slew FSW node and the truth-side evaluator of the slew.
//
// Ports of kind `cmg_slew_evaluator` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   truth  in  satsim/plant/truth  PlantTruth  every step
//
// Ports of kind `fsw_cmg_slew` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   attitude  in   satsim/dev/attitude/meas  AttitudeMeasurement  `rate_hz` (20 Hz in cmg_roll30)
//   cmg       in   satsim/dev/cmg/status     CmgStatus            device `rate_hz` (10 Hz default)
//   cmg_cmd   out  satsim/dev/cmg/cmd        CmgCommand           control rate
//   gnss      in   satsim/dev/gnss/meas      GnssMeasurement      1/T_p
//   status    out  satsim/fsw/status         FswStatus            FSW period (1 s in tumble)
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {

std::unique_ptr<runtime::Node> MakeCmgSlewNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& CmgSlewPorts();   // the kind's port table (above)
std::unique_ptr<runtime::Node> MakeCmgSlewEvaluatorNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& CmgSlewEvaluatorPorts();   // the kind's port table (above)

}  // namespace satsim::nodes
