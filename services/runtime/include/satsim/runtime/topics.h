// The topics: one table (name in code, topic, type, QoS kind, whether the name is a prefix followed by
// "/<process>"), from which the constants below and topic_table.h's rows come. docs/icd.md is the contract
// for people; the test TopicTable.* checks it, the IDL and the type registry against this table.
#pragma once

// X(constant, topic, type in satsim::msg, QoS kind, per-process prefix)
#define SATSIM_TOPICS(X) \
  X(kStepBegin, "satsim/clock/step_begin", StepBegin, clock, false)                          \
  X(kStepDone, "satsim/clock/step_done", StepDone, clock, true)                              \
  X(kRecorderReady, "satsim/clock/recorder_ready", StepDone, clock, false)                   \
  X(kRecordTap, "satsim/record/tap", TapBatch, command, true)                                \
  X(kFrame, "satsim/frame", Frame, clock, true)                                              \
  X(kPlantTruth, "satsim/plant/truth", PlantTruth, data, false)                              \
  X(kEnvironment, "satsim/plant/environment", Environment, data, false)                      \
  X(kOrbitEvent, "satsim/plant/event", OrbitEvent, data, false)                              \
  X(kDeviceFailure, "satsim/dev/failure", DeviceFailureCommand, command, false)              \
  X(kDeviceFailureStatus, "satsim/dev/failure/status", DeviceFailureStatus, command, false)  \
  X(kMagnetometerMeas, "satsim/dev/magnetometer/meas", MagnetometerMeasurement, data, false) \
  X(kAttitudeMeas, "satsim/dev/attitude/meas", AttitudeMeasurement, data, false)             \
  X(kGnssMeas, "satsim/dev/gnss/meas", GnssMeasurement, data, false)                         \
  X(kMtbCommand, "satsim/dev/mtb/cmd", MagnetorquerCommand, command, false)                  \
  X(kMtbStatus, "satsim/dev/mtb/status", MagnetorquerStatus, data, false)                    \
  X(kMtbActuation, "satsim/act/mtb", MagnetorquerActuation, data, false)                     \
  X(kCmgCommand, "satsim/dev/cmg/cmd", CmgCommand, command, false)                           \
  X(kCmgStatus, "satsim/dev/cmg/status", CmgStatus, data, false)                             \
  X(kCmgActuation, "satsim/act/cmg", CmgActuation, data, false)                              \
  X(kSadCommand, "satsim/dev/sad/cmd", SolarArrayCommand, command, false)                    \
  X(kSadStatus, "satsim/dev/sad/status", SolarArrayStatus, data, false)                      \
  X(kSadActuation, "satsim/act/sad", SolarArrayActuation, data, false)                       \
  X(kThrusterCommand, "satsim/dev/thruster/cmd", ThrusterCommand, command, false)            \
  X(kThrusterStatus, "satsim/dev/thruster/status", ThrusterStatus, data, false)              \
  X(kThrusterActuation, "satsim/act/thruster", ThrusterActuation, data, false)               \
  X(kAttitudeCommand, "satsim/act/attitude", AttitudeCommand, data, false)                   \
  X(kGroundUplink, "satsim/ground/uplink", Telecommand, command, false)                      \
  X(kGroundUplinkImmediate, "satsim/ground/uplink/immediate", Telecommand, command, false)   \
  X(kGroundUplinkStatus, "satsim/ground/uplink/status", UplinkStatus, command, false)        \
  X(kFswStatus, "satsim/fsw/status", FswStatus, data, false)                                 \
  X(kFswTelemetry, "satsim/fsw/telemetry", FswTelemetry, data, false)                        \
  X(kTelecommand, "satsim/tc", Telecommand, command, false)                                  \
  X(kTelecommandAck, "satsim/tc/ack", TelecommandAck, command, false)                        \
  X(kCorrectionPlan, "satsim/ground/plan", CorrectionPlan, state, false)                     \
  X(kGroundContact, "satsim/ground/contact", GroundContact, data, false)

namespace satsim::topics {

#define SATSIM_TOPIC_CONSTANT(k, topic, type, qos, prefix) inline constexpr const char* k = topic;
SATSIM_TOPICS(SATSIM_TOPIC_CONSTANT)
#undef SATSIM_TOPIC_CONSTANT

}  // namespace satsim::topics
