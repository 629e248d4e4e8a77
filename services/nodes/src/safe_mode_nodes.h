// Paper 000: the safe-mode FSW node and the truth-side evaluator of its results.
//
// Ports of kind `fsw_safe_mode` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   gnss          in   satsim/dev/gnss/meas          GnssMeasurement          1/T_p
//   magnetometer  in   satsim/dev/magnetometer/meas  MagnetometerMeasurement  `rate_hz` (1 Hz in paper 000)
//   mtb_cmd       out  satsim/dev/mtb/cmd            MagnetorquerCommand      1/T_u
//   sad           in   satsim/dev/sad/status         SolarArrayStatus         device `rate_hz`
//   sad_cmd       out  satsim/dev/sad/cmd            SolarArrayCommand        on command
//   status        out  satsim/fsw/status             FswStatus                FSW period (1 s in tumble)
//
// Ports of kind `safe_mode_evaluator` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   environment  in  satsim/plant/environment  Environment            every step
//   events       in  satsim/plant/event        OrbitEvent             on event (root-found inside the last step)
//   fsw          in  satsim/fsw/status         FswStatus              FSW period (1 s in tumble)
//   mtb          in  satsim/act/mtb            MagnetorquerActuation  device `rate_hz` (mean dipole of the interval)
//   truth        in  satsim/plant/truth        PlantTruth             every step
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {

std::unique_ptr<runtime::Node> MakeSafeModeNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& SafeModePorts();   // the kind's port table (above)
std::unique_ptr<runtime::Node> MakeSafeModeEvaluatorNode(const runtime::NodeSpec& spec,
                                                         const runtime::Scenario& scenario);
const runtime::PortTable& SafeModeEvaluatorPorts();   // the kind's port table (above)

}  // namespace satsim::nodes
