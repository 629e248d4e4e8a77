// PUS-C (ECSS-E-ST-70-41C) telecommand and telemetry packets on CCSDS Space Packets (ccsds.h), the
// failure codes of request verification, and the one table that maps the spacecraft's telecommand
// dictionary (telecommand_dictionary.h) onto PUS services: the single source of the link's encoder and
// decoder and of the mission database generated from it. No DDS, no sockets. docs/ground-link.md.
//
// TC packet:  primary header (6) | TC secondary header (5) | application data | packet error control (2)
//   TC secondary header: PUS version 2 (4 bits) | acknowledgement flags (4 bits) | service type (8) |
//                        message subtype (8) | source ID (16)
// TM packet:  primary header (6) | TM secondary header (13) | source data | packet error control (2)
//   TM secondary header: PUS version 2 (4 bits) | spacecraft time reference status (4 bits) |
//                        service type (8) | message subtype (8) | message type counter (16) |
//                        destination ID (16) | time (CUC 4+2, 6)
// The packet error control is CRC-16/CCITT-FALSE over every octet of the packet before it.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "satsim/link/ccsds.h"
#include "satsim/link/telecommand_frame.h"

namespace satsim::link {

constexpr uint8_t kPusVersion = 2;
constexpr size_t kTcSecondaryHeaderOctets = 5;
constexpr size_t kTmSecondaryHeaderOctets = 13;
constexpr size_t kPacketErrorControlOctets = 2;
constexpr size_t kMaxPacketOctets = kPrimaryHeaderOctets + 65536;
// The UDP ports of the ground link unless the scenario says otherwise (YAMCS's simulator examples' ports).
constexpr int kDefaultTcPort = 10025;
constexpr int kDefaultTmPort = 10015;
// A spacecraft's APID unless the scenario says otherwise: 99 + its id (100 for spacecraft 1), at most 2046.
constexpr int DefaultApid(int spacecraft_id) { return spacecraft_id + 99 < kApidMax - 1 ? spacecraft_id + 99 : kApidMax - 1; }

// The TC's acknowledgement flags (the low 4 bits of its first secondary-header octet): which successful
// verification stages the source wants reported. Failures are always reported.
enum AckFlag : uint8_t { kAckAcceptance = 0x1, kAckStart = 0x2, kAckProgress = 0x4, kAckCompletion = 0x8 };
constexpr uint8_t kAckAll = kAckAcceptance | kAckStart | kAckProgress | kAckCompletion;

struct TcPacket {
  uint16_t apid = 0;
  uint16_t sequence_count = 0;   // 0..16383
  uint8_t ack_flags = kAckAcceptance | kAckCompletion;
  uint8_t service = 0;
  uint8_t subtype = 0;
  uint16_t source_id = 0;
  std::vector<uint8_t> app_data;
};

struct TmPacket {
  uint16_t apid = 0;
  uint16_t sequence_count = 0;   // 0..16383, per APID
  uint8_t time_reference_status = 0;
  uint8_t service = 0;
  uint8_t subtype = 0;
  uint16_t message_type_counter = 0;
  uint16_t destination_id = 0;
  CucTime time;
  std::vector<uint8_t> source_data;
};

// Whole packets with their packet error control. Refused (std::invalid_argument naming the field): a
// header field too wide for its bits, or a packet longer than a space packet can be.
std::vector<uint8_t> EncodeTc(const TcPacket& p);
std::vector<uint8_t> EncodeTm(const TmPacket& p);

// The request ID of a TC: the first 4 octets of its primary header (version, type, secondary header
// flag, APID, sequence flags, sequence count), big-endian.
uint32_t RequestIdOf(const uint8_t* primary_header);
uint16_t ApidOfRequest(uint32_t request_id);
uint16_t SequenceCountOfRequest(uint32_t request_id);

// The failure codes of request verification's failure reports (TM(1,2), (1,4), (1,8)): each report's
// data is the code (16 bits) and a text (one octet of length, then ASCII) naming the field and the
// limit. The table in docs/ground-link.md is FailureCodeTable().
enum class FailureCode : uint16_t {
  kNone = 0,
  kPacketHeader = 1,        // packet version, type, secondary header flag or sequence flags not as a TC's
  kLength = 2,              // the packet data length does not match the datagram, or is too short
  kCrc = 3,                 // the packet error control does not match
  kPusVersion = 4,          // the TC secondary header's PUS version is not 2
  kUnknownService = 5,      // the service type and subtype are not implemented
  kApplicationData = 6,     // the application data's length does not match the request's definition
  kArgumentRange = 7,       // an argument is out of its range (the text names it)
  kSequence = 8,            // the on-board sequence window refused the request
  kQueueFull = 9,           // the on-board telecommand queue or the time-based schedule is full
  kReleaseTime = 10,        // a time-tagged activity's release time is not ahead of on-board time
  kScheduleDisabled = 11,   // an activity's release time came while the schedule's release was disabled (TC(11,2))
  kRefused = 12,            // the flight software refused it for another reason (the text is its own)
  kExecutionFailed = 13,    // accepted, but its execution failed
  kNotInContact = 14,       // the ground station is not in contact: the TC waits for the next contact
};
struct FailureCodeInfo {
  FailureCode code;
  const char* name;      // "CRC"
  const char* meaning;
};
const std::vector<FailureCodeInfo>& FailureCodeTable();
const char* FailureCodeName(FailureCode c);

// A received datagram checked as a TC of `apid`, in this order:
//   shorter than a primary header, or another APID: silent (no report: on a real link the packet is not
//   this spacecraft's, or carries no request ID) -> silent = true;
//   version 0, type TC, secondary header flag 1, sequence flags 0b11 -> kPacketHeader;
//   packet data length + 7 = the datagram's length, and room for the secondary header and the packet
//   error control -> kLength;
//   packet error control -> kCrc;
//   PUS version 2 -> kPusVersion.
// `reason` names the field and what was expected.
struct TcCheck {
  bool ok = false;
  bool silent = false;
  uint32_t request_id = 0;
  TcPacket packet;
  FailureCode code = FailureCode::kNone;
  std::string reason;
};
TcCheck CheckTc(const uint8_t* data, size_t n, uint16_t apid);

// A received datagram decoded as TM (for the ground tools): the same checks for type TM, any APID.
struct TmCheck {
  bool ok = false;
  TmPacket packet;
  std::string reason;
};
TmCheck CheckTm(const uint8_t* data, size_t n);

// ---- The services -------------------------------------------------------------------------------------
enum PusService : uint8_t {
  kServiceVerification = 1,
  kServiceHousekeeping = 3,
  kServiceEvent = 5,
  kServiceScheduling = 11,
  kServiceTest = 17,
  kServiceSpacecraft = 128,   // private: the spacecraft's own telecommands (the dictionary's)
};

// The wire type of a parameter or argument, with its PUS parameter type and format codes (PTC, PFC).
enum class WireType : uint8_t { kUint8, kInt8, kUint16, kUint32, kFloat64, kCuc, kText };
size_t WireOctets(WireType t);   // 0 for kText (variable)
const char* WireTypeName(WireType t);

struct PusField {
  std::string name;     // "duration"
  WireType type;
  std::string unit;     // "s" or ""
  double min = 0, max = 0;   // the range checked on board (for numbers; both 0: none)
};

// Every packet the link understands (TC) or emits (TM): the table the encoder, the decoder, the docs and
// the mission database come from. Variable parts (the schedule's activities, housekeeping structures,
// event data) are described in `layout`.
struct PusPacketDefinition {
  bool telecommand;
  uint8_t service, subtype;
  std::string name;                 // "TC(17,1) are-you-alive connection test"
  std::vector<PusField> fields;     // the fixed part of the data field, in order
  std::string layout;               // the rest, in words ("" if none)
  int32_t command = -1;             // the dictionary's TelecommandId for service 128, else -1
};
const std::vector<PusPacketDefinition>& PusPackets();
// The packet's name in the mission database and the COSMOS definitions: "TC_17_1", "TM_1_2".
std::string PacketName(const PusPacketDefinition& p);
const PusPacketDefinition* FindPusPacket(bool telecommand, uint8_t service, uint8_t subtype);

// The spacecraft's telecommands as TC(128, command + 1) (subtype 0 is not used): the arguments in the
// dictionary's order, integers in the smallest of uint8/int8 that holds their range, the rest as IEEE
// binary64.
uint8_t SubtypeOfCommand(int32_t command);
int32_t CommandOfSubtype(uint8_t subtype);   // -1 if none
std::vector<uint8_t> EncodeCommandData(const TcFrame& f);
// The application data of TC(128, subtype) into a frame's command and args (sequence number, time and
// CRC are the link's to set): kUnknownService, kApplicationData (length) or kArgumentRange (the
// dictionary's check, CheckArguments) on failure, with the reason.
struct CommandDecode {
  FailureCode code = FailureCode::kNone;
  std::string reason;
  TcFrame frame;
};
CommandDecode DecodeCommandData(uint8_t subtype, const std::vector<uint8_t>& app_data);

// ST[11]'s TC(11,4) application data: N (16 bits), then N times (release time CUC 4+2, a complete TC
// packet with its own primary header and packet error control). Also TM(11,10)'s source data.
struct ScheduledActivity {
  CucTime release_time;
  std::vector<uint8_t> packet;
};
std::vector<uint8_t> EncodeActivities(const std::vector<ScheduledActivity>& a);
// kApplicationData with the reason (naming the activity and its field) when the data does not hold
// exactly N activities.
struct ActivitiesDecode {
  FailureCode code = FailureCode::kNone;
  std::string reason;
  std::vector<ScheduledActivity> activities;
};
ActivitiesDecode DecodeActivities(const std::vector<uint8_t>& data);

// A sender's telecommand frames as ST[11] activities (what `satsim-ground uplink --ccsds` and the ground
// station's planner on the link send): each frame a TC(128,x) with `activity_flags`, released at
// `tai_of(frame.exec_time_ns)`, at most `per_packet` in one TC(11,4), which asks for acceptance and
// completion. `*sequence_count` is the sender's count for the APID (each packet takes the next, modulo 16,384).
// The frames' own sequence numbers and CRC-32 are not sent (the link numbers the on-board telecommands).
struct ActivityUplink {
  std::vector<uint8_t> packet;                 // the TC(11,4)
  uint32_t request_id = 0;                     // its request ID
  std::vector<uint32_t> activity_requests;     // each activity's request ID, in order
  std::vector<size_t> frames;                  // each activity's index in the frames given
};
std::vector<ActivityUplink> EncodeActivityUplinks(const std::vector<TcFrame>& frames, uint16_t apid, uint16_t source_id,
                                                  uint16_t* sequence_count, const std::function<double(int64_t)>& tai_of,
                                                  uint8_t activity_flags, size_t per_packet = 1000);

// ST[03]'s housekeeping structures (TM(3,25): the structure ID, then its parameters in order, each an IEEE
// binary64; a parameter not known yet, or of a device the spacecraft does not have, is NaN). A parameter is
// a point of the FSW's telemetry (FswTelemetry's points, named as there), or one of the link's own values:
// "link.health.<device kind>" (the health of the spacecraft's device of that kind, instance 1: the
// DeviceHealth value, 0 NOMINAL .. 5 FAILED) and "link.schedule.<name>" (the time-based schedule's state).
struct HousekeepingParameter {
  std::string name;    // "p_NB_N_0" (the mission database's name)
  std::string point;   // "p_NB_N[0]" (the FSW telemetry point) or "link.health.gnss"
  std::string unit;    // "m"
};
// The device kinds of the device-health structure (2), in its order.
const std::vector<std::string>& HealthStructureDeviceKinds();
constexpr uint16_t kStructureOrbitFsw = 1, kStructureDeviceHealth = 2, kStructureSchedule = 3;
struct HousekeepingStructure {
  uint16_t id;
  std::string name;
  std::vector<HousekeepingParameter> parameters;
};
const std::vector<HousekeepingStructure>& HousekeepingStructures();

// ST[05]'s events: TM(5, severity) with the event ID (16 bits), then the auxiliary data: the request ID of
// the telecommand concerned (32 bits), the failure code (16 bits, 0 for none) and a text.
struct EventDefinition {
  uint16_t id;
  uint8_t subtype;     // 1 informative, 2 low, 3 medium, 4 high severity
  const char* name;
  const char* meaning;
};
const std::vector<EventDefinition>& EventDefinitions();
enum EventId : uint16_t {
  kEventTcExecuted = 1, kEventTcRefused = 2, kEventTcExecutionFailed = 3, kEventModeChanged = 4, kEventBurnStarted = 5,
  kEventBurnEnded = 6, kEventDeviceRecovered = 7, kEventDeviceDegraded = 8, kEventDeviceFailed = 9,
  kEventActivityNotReleased = 10, kEventScheduleReleaseEnabled = 11, kEventScheduleReleaseDisabled = 12,
  kEventScheduleReset = 13, kEventTcWaitingForContact = 14, kEventContactAcquired = 15, kEventContactLost = 16
};
const EventDefinition* FindEvent(uint16_t id);
std::vector<uint8_t> EventData(uint16_t event_id, uint32_t request_id, FailureCode code, const std::string& text);

// The TAI seconds since 1958-01-01T00:00:00 TAI (the CUC epoch of the mission database, CCSDS 301.0-B-4's
// level-1 epoch) of a POSIX time with `leap_seconds` = TAI - UTC.
double TaiSecondsOf(int64_t unix_ns, int leap_seconds);
constexpr double kUnixEpochInTai1958 = 378691200.0;   // 4,383 days from 1958-01-01 to 1970-01-01

// ST[01] reports' source data: the request ID, and for failures the code and the text.
std::vector<uint8_t> VerificationData(uint32_t request_id, FailureCode code = FailureCode::kNone,
                                      const std::string& text = "");

// One line that says what a TM is, its data decoded by the tables above: "TM(1,2) failed acceptance ...
// request 0x1864c001 (APID 100, sequence 1): CRC (3): packet error control = ...". For logs and
// `satsim-ground tm`; never throws (undecodable data is said to be so).
std::string DescribeTm(const TmPacket& p);

}  // namespace satsim::link
