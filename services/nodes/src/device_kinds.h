// The device kinds: their factories and port tables (the common base, DeviceNode, is device_node.h;
// docs/hardware.md gives each one's topics, rates, units and frames).
//
// Ports of kind `attitude_sensor` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   failure         in   satsim/dev/failure         DeviceFailureCommand  on command
//   failure_status  out  satsim/dev/failure/status  DeviceFailureStatus   on each health change
//   meas            out  satsim/dev/attitude/meas   AttitudeMeasurement   `rate_hz` (20 Hz in cmg_roll30)
//   truth           in   satsim/plant/truth         PlantTruth            every step
//
// Ports of kind `cmg` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   actuation       out  satsim/act/cmg             CmgActuation          device `rate_hz`
//   cmd             in   satsim/dev/cmg/cmd         CmgCommand            control rate
//   failure         in   satsim/dev/failure         DeviceFailureCommand  on command
//   failure_status  out  satsim/dev/failure/status  DeviceFailureStatus   on each health change
//   status          out  satsim/dev/cmg/status      CmgStatus             device `rate_hz` (10 Hz default)
//   truth           in   satsim/plant/truth         PlantTruth            every step
//
// Ports of kind `gnss` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   environment     in   satsim/plant/environment   Environment           every step
//   failure         in   satsim/dev/failure         DeviceFailureCommand  on command
//   failure_status  out  satsim/dev/failure/status  DeviceFailureStatus   on each health change
//   meas            out  satsim/dev/gnss/meas       GnssMeasurement       1/T_p
//   truth           in   satsim/plant/truth         PlantTruth            every step
//
// Ports of kind `magnetorquer` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   actuation       out  satsim/act/mtb             MagnetorquerActuation  device `rate_hz` (mean dipole of the interval)
//   cmd             in   satsim/dev/mtb/cmd         MagnetorquerCommand    1/T_u
//   failure         in   satsim/dev/failure         DeviceFailureCommand   on command
//   failure_status  out  satsim/dev/failure/status  DeviceFailureStatus    on each health change
//   status          out  satsim/dev/mtb/status      MagnetorquerStatus     device `rate_hz`
//
// Ports of kind `solar_array_drive` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   actuation       out  satsim/act/sad             SolarArrayActuation   device `rate_hz`
//   cmd             in   satsim/dev/sad/cmd         SolarArrayCommand     on command
//   failure         in   satsim/dev/failure         DeviceFailureCommand  on command
//   failure_status  out  satsim/dev/failure/status  DeviceFailureStatus   on each health change
//   status          out  satsim/dev/sad/status      SolarArrayStatus      device `rate_hz`
//
// Ports of kind `thruster` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   actuation       out  satsim/act/thruster         ThrusterActuation     as the status
//   cmd             in   satsim/dev/thruster/cmd     ThrusterCommand       on command
//   failure         in   satsim/dev/failure          DeviceFailureCommand  on command
//   failure_status  out  satsim/dev/failure/status   DeviceFailureStatus   on each health change
//   status          out  satsim/dev/thruster/status  ThrusterStatus        device `rate_hz`, and when the valve changes by itself
//
// Ports of kind `magnetometer_bridge` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   environment  in   satsim/plant/environment      Environment              every step
//   meas         out  satsim/dev/magnetometer/meas  MagnetometerMeasurement  as the hardware answers, at rate_hz
//
// Ports of kind `gnss_nmea_bridge` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   meas  out  satsim/dev/gnss/meas  GnssMeasurement  each fix the receiver sends, at rate_hz
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {

std::unique_ptr<runtime::Node> MakeGnssNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& GnssPorts();   // the kind's port table (above)
std::unique_ptr<runtime::Node> MakeAttitudeSensorNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& AttitudeSensorPorts();   // the kind's port table (above)
std::unique_ptr<runtime::Node> MakeMagnetorquerNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& MagnetorquerPorts();   // the kind's port table (above)
std::unique_ptr<runtime::Node> MakeCmgNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& CmgPorts();   // the kind's port table (above)
std::unique_ptr<runtime::Node> MakeSolarArrayDriveNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& SolarArrayDrivePorts();   // the kind's port table (above)
std::unique_ptr<runtime::Node> MakeThrusterNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& ThrusterPorts();   // the kind's port table (above)

}  // namespace satsim::nodes

namespace satsim::nodes {
std::unique_ptr<runtime::Node> MakeMagnetometerBridgeNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& MagnetometerBridgePorts();   // the kind's port table (above)
std::unique_ptr<runtime::Node> MakeGnssNmeaBridgeNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
const runtime::PortTable& GnssNmeaBridgePorts();
}  // namespace satsim::nodes
