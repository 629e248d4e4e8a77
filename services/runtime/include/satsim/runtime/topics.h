// Topic names (docs/icd.md is the contract; keep both in step).
#pragma once

namespace satsim::topics {

inline constexpr const char* kStepBegin = "satsim/clock/step_begin";
inline constexpr const char* kStepDone = "satsim/clock/step_done";
// A recorder's READY (StepDone, state NODE_READY): all of its readers are matched (docs/recording.md).
inline constexpr const char* kRecorderReady = "satsim/clock/recorder_ready";
// A node process's recording tap (TapBatch), + "/" + the process name (docs/recording.md).
inline constexpr const char* kRecordTap = "satsim/record/tap";
inline constexpr const char* kPlantTruth = "satsim/plant/truth";
inline constexpr const char* kEnvironment = "satsim/plant/environment";
inline constexpr const char* kOrbitEvent = "satsim/plant/event";
inline constexpr const char* kDeviceFailure = "satsim/dev/failure";
inline constexpr const char* kDeviceFailureStatus = "satsim/dev/failure/status";
inline constexpr const char* kMagnetometerMeas = "satsim/dev/magnetometer/meas";
inline constexpr const char* kAttitudeMeas = "satsim/dev/attitude/meas";
inline constexpr const char* kGnssMeas = "satsim/dev/gnss/meas";
inline constexpr const char* kMtbCommand = "satsim/dev/mtb/cmd";
inline constexpr const char* kMtbStatus = "satsim/dev/mtb/status";
inline constexpr const char* kMtbActuation = "satsim/act/mtb";
inline constexpr const char* kCmgCommand = "satsim/dev/cmg/cmd";
inline constexpr const char* kCmgStatus = "satsim/dev/cmg/status";
inline constexpr const char* kCmgActuation = "satsim/act/cmg";
inline constexpr const char* kSadCommand = "satsim/dev/sad/cmd";
inline constexpr const char* kSadStatus = "satsim/dev/sad/status";
inline constexpr const char* kSadActuation = "satsim/act/sad";
inline constexpr const char* kThrusterCommand = "satsim/dev/thruster/cmd";
inline constexpr const char* kThrusterStatus = "satsim/dev/thruster/status";
inline constexpr const char* kThrusterActuation = "satsim/act/thruster";
inline constexpr const char* kAttitudeCommand = "satsim/act/attitude";
inline constexpr const char* kGroundUplink = "satsim/ground/uplink";
inline constexpr const char* kFswStatus = "satsim/fsw/status";
inline constexpr const char* kFswTelemetry = "satsim/fsw/telemetry";
inline constexpr const char* kTelecommand = "satsim/tc";
inline constexpr const char* kTelecommandAck = "satsim/tc/ack";
inline constexpr const char* kCorrectionPlan = "satsim/ground/plan";

}  // namespace satsim::topics
