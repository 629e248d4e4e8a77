// Paper 002's orbit maintenance in the loop: the orbit FSW (telecommands, burns), the ground station
// (planner, uplink, relay of an operator's telecommands), the CCSDS/PUS ground link (docs/ground-link.md)
// and the truth-side evaluator.
//
// Ports of kind `fsw_orbit` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   ack           out  satsim/tc/ack               TelecommandAck   one per telecommand (ACK/NACK), then one at its execution
//   attitude      out  satsim/act/attitude         AttitudeCommand  on change (every `aim_step_s` during burns)
//   gnss          in   satsim/dev/gnss/meas        GnssMeasurement  1/T_p
//   status        out  satsim/fsw/status           FswStatus        FSW period (1 s in tumble)
//   tc            in   satsim/tc                   Telecommand      on uplink
//   telemetry     out  satsim/fsw/telemetry        FswTelemetry     downlink rate
//   thruster      in   satsim/dev/thruster/status  ThrusterStatus   device `rate_hz`, and when the valve changes by itself
//   thruster_cmd  out  satsim/dev/thruster/cmd     ThrusterCommand  on command
//
// Ports of kind `ground_station` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   acks       in   satsim/tc/ack          TelecommandAck  one per telecommand (ACK/NACK), then one at its execution
//   contact    out  satsim/ground/contact  GroundContact   each contact scheduled, at its start (acquired or missed) and end (ended or lost)
//   plan       out  satsim/ground/plan     CorrectionPlan  per planning cycle
//   tc         out  satsim/tc              Telecommand     on uplink
//   telemetry  in   satsim/fsw/telemetry   FswTelemetry    downlink rate
//   truth      in   satsim/plant/truth     PlantTruth      every step
//   uplink     in   satsim/ground/uplink   Telecommand     on an operator's uplink
//   uplink_immediate  in   satsim/ground/uplink/immediate  Telecommand   on an operator's uplink
//   uplink_status     out  satsim/ground/uplink/status     UplinkStatus  one per decision on an operator's telecommand: QUEUED (with the next contact), SENT, REFUSED (immediate, out of contact), EXPIRED
//
// Ports of kind `ccsds_link` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   acks           in   satsim/tc/ack              TelecommandAck       one per telecommand (ACK/NACK), then one at its execution
//   device_health  in   satsim/dev/failure/status  DeviceFailureStatus  on each health change
//   tc             out  satsim/tc                  Telecommand          on uplink
//   telemetry      in   satsim/fsw/telemetry       FswTelemetry         downlink rate
//   truth          in   satsim/plant/truth         PlantTruth           every step (read with a `site`: the contacts)
//
// Ports of kind `maintenance_evaluator` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   environment  in  satsim/plant/environment    Environment     every step
//   events       in  satsim/plant/event          OrbitEvent      on event (root-found inside the last step)
//   thruster     in  satsim/dev/thruster/status  ThrusterStatus  device `rate_hz`, and when the valve changes by itself
//   truth        in  satsim/plant/truth          PlantTruth      every step
//
// Ports of kind `contact_evaluator` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   contact  in  satsim/ground/contact  GroundContact  each contact scheduled, at its start (acquired or missed) and end (ended or lost)
//   tc       in  satsim/tc              Telecommand    on uplink
//   truth    in  satsim/plant/truth     PlantTruth     every step
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {

std::unique_ptr<runtime::Node> MakeOrbitFswNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& OrbitFswPorts();   // the kind's port table (above)
std::unique_ptr<runtime::Node> MakeGroundStationNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& GroundStationPorts();   // the kind's port table (above)
std::unique_ptr<runtime::Node> MakeCcsdsLinkNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& CcsdsLinkPorts();   // the kind's port table (above)
std::unique_ptr<runtime::Node> MakeMaintenanceEvaluatorNode(const runtime::NodeSpec& spec,
                                                            const runtime::Scenario& scenario);
const runtime::PortTable& MaintenanceEvaluatorPorts();   // the kind's port table (above)
std::unique_ptr<runtime::Node> MakeContactEvaluatorNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& ContactEvaluatorPorts();   // the kind's port table (above)

}  // namespace satsim::nodes
