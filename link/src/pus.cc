#include "satsim/link/pus.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "satsim/link/telecommand_dictionary.h"

namespace satsim::link {

namespace {

std::string Hex16(uint16_t v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%04X", v);
  return buf;
}

void AppendPec(std::vector<uint8_t>& packet) {
  const uint16_t pec = Crc16CcittFalse(packet.data(), packet.size());
  packet.push_back(static_cast<uint8_t>(pec >> 8));
  packet.push_back(static_cast<uint8_t>(pec));
}

std::vector<uint8_t> Encode(PacketType type, uint16_t apid, uint16_t sequence_count, const std::vector<uint8_t>& data_field) {
  const size_t data_octets = data_field.size() + kPacketErrorControlOctets;
  if (data_octets > 65536) {
    throw std::invalid_argument("space packet data field of " + std::to_string(data_octets) +
                                " octets is longer than 65,536 (the packet data length's 16 bits)");
  }
  SpacePacketHeader h;
  h.type = type;
  h.apid = apid;
  h.sequence_count = sequence_count;
  h.data_length = static_cast<uint16_t>(data_octets - 1);
  std::vector<uint8_t> out(kPrimaryHeaderOctets);
  WritePrimaryHeader(h, out.data());
  out.insert(out.end(), data_field.begin(), data_field.end());
  AppendPec(out);
  return out;
}

// The checks both directions share: header fields, length, packet error control, PUS version. "" or the
// reason; `code` set to the failure.
std::string CheckPacket(const uint8_t* data, size_t n, PacketType type, size_t secondary_octets, FailureCode* code) {
  const SpacePacketHeader h = ReadPrimaryHeader(data);
  const char* kind = type == PacketType::kTelecommand ? "TC" : "TM";
  *code = FailureCode::kPacketHeader;
  if (h.version != 0) return "packet version = " + std::to_string(h.version) + ", not 0";
  if (h.type != type) return std::string("packet type = ") + std::to_string(static_cast<int>(h.type)) + ", not " +
                             (type == PacketType::kTelecommand ? "1 (TC)" : "0 (TM)");
  if (!h.secondary_header) return std::string("secondary header flag = 0, not 1 (every ") + kind + " has a PUS secondary header)";
  if (h.sequence_flags != 3) return "sequence flags = " + std::to_string(h.sequence_flags) + ", not 3 (unsegmented)";
  *code = FailureCode::kLength;
  const size_t declared = static_cast<size_t>(h.data_length) + 1 + kPrimaryHeaderOctets;
  if (declared != n) {
    return "packet data length = " + std::to_string(h.data_length) + " gives a packet of " + std::to_string(declared) +
           " octets, the datagram has " + std::to_string(n);
  }
  const size_t minimum = kPrimaryHeaderOctets + secondary_octets + kPacketErrorControlOctets;
  if (n < minimum) {
    return "packet of " + std::to_string(n) + " octets is shorter than a " + kind + "'s headers and packet error control (" +
           std::to_string(minimum) + ")";
  }
  *code = FailureCode::kCrc;
  const uint16_t pec = static_cast<uint16_t>((data[n - 2] << 8) | data[n - 1]);
  const uint16_t computed = Crc16CcittFalse(data, n - 2);
  if (pec != computed) return "packet error control = " + Hex16(pec) + ", the packet's CRC-16 is " + Hex16(computed);
  *code = FailureCode::kPusVersion;
  const uint8_t version = data[kPrimaryHeaderOctets] >> 4;
  if (version != kPusVersion) return "PUS version = " + std::to_string(version) + ", not 2 (PUS-C)";
  *code = FailureCode::kNone;
  return "";
}

WireType WireTypeOf(const TcArgument& a) {
  if (a.integer && a.min >= 0 && a.max <= 255) return WireType::kUint8;
  if (a.integer && a.min >= -128 && a.max <= 127) return WireType::kInt8;
  if (a.integer && a.min >= 0 && a.max <= 65535) return WireType::kUint16;
  return WireType::kFloat64;
}

std::string FieldName(const char* name) {
  std::string s;
  for (const char* c = name; *c; ++c) s += (*c == ' ' || *c == '.') ? '_' : *c;
  return s;
}

}  // namespace

std::vector<uint8_t> EncodeTc(const TcPacket& p) {
  std::vector<uint8_t> field;
  field.reserve(kTcSecondaryHeaderOctets + p.app_data.size());
  if (p.ack_flags > 0xF) throw std::invalid_argument("TC ack_flags = " + std::to_string(p.ack_flags) + " does not fit its 4 bits");
  field.push_back(static_cast<uint8_t>((kPusVersion << 4) | p.ack_flags));
  field.push_back(p.service);
  field.push_back(p.subtype);
  field.push_back(static_cast<uint8_t>(p.source_id >> 8));
  field.push_back(static_cast<uint8_t>(p.source_id));
  field.insert(field.end(), p.app_data.begin(), p.app_data.end());
  return Encode(PacketType::kTelecommand, p.apid, p.sequence_count, field);
}

std::vector<uint8_t> EncodeTm(const TmPacket& p) {
  if (p.time_reference_status > 0xF) {
    throw std::invalid_argument("TM time_reference_status = " + std::to_string(p.time_reference_status) + " does not fit its 4 bits");
  }
  OctetWriter w;
  w.U8(static_cast<uint8_t>((kPusVersion << 4) | p.time_reference_status));
  w.U8(p.service);
  w.U8(p.subtype);
  w.U16(p.message_type_counter);
  w.U16(p.destination_id);
  w.Cuc(p.time);
  w.Bytes(p.source_data.data(), p.source_data.size());
  return Encode(PacketType::kTelemetry, p.apid, p.sequence_count, w.bytes());
}

uint32_t RequestIdOf(const uint8_t* h) {
  return (static_cast<uint32_t>(h[0]) << 24) | (static_cast<uint32_t>(h[1]) << 16) | (static_cast<uint32_t>(h[2]) << 8) | h[3];
}
uint16_t ApidOfRequest(uint32_t request_id) { return (request_id >> 16) & kApidMax; }
uint16_t SequenceCountOfRequest(uint32_t request_id) { return request_id & (kSequenceCountModulo - 1); }

const std::vector<FailureCodeInfo>& FailureCodeTable() {
  static const std::vector<FailureCodeInfo> table = {
      {FailureCode::kPacketHeader, "PACKET_HEADER", "packet version, type, secondary header flag or sequence flags are not a TC's"},
      {FailureCode::kLength, "LENGTH", "the packet data length does not match the datagram, or leaves no room for the headers"},
      {FailureCode::kCrc, "CRC", "the packet error control is not the packet's CRC-16/CCITT-FALSE"},
      {FailureCode::kPusVersion, "PUS_VERSION", "the TC secondary header's PUS version is not 2"},
      {FailureCode::kUnknownService, "UNKNOWN_SERVICE", "the service type and message subtype are not implemented"},
      {FailureCode::kApplicationData, "APPLICATION_DATA", "the application data's length or structure is not the request's"},
      {FailureCode::kArgumentRange, "ARGUMENT_RANGE", "an argument is outside its range (the text names it and the range)"},
      {FailureCode::kSequence, "SEQUENCE", "the on-board sequence window refused the request"},
      {FailureCode::kQueueFull, "QUEUE_FULL", "the on-board telecommand queue or the time-based schedule is full"},
      {FailureCode::kReleaseTime, "RELEASE_TIME", "a release or execution time is not far enough ahead of on-board time, or too far"},
      {FailureCode::kScheduleDisabled, "SCHEDULE_DISABLED", "the time-based schedule's release is disabled"},
      {FailureCode::kRefused, "REFUSED", "the flight software refused the request (the text is its reason)"},
      {FailureCode::kExecutionFailed, "EXECUTION_FAILED", "accepted, but its execution failed"},
      {FailureCode::kNotInContact, "NOT_IN_CONTACT", "the ground station is not in contact with the spacecraft"},
  };
  return table;
}

const char* FailureCodeName(FailureCode c) {
  for (const auto& f : FailureCodeTable()) {
    if (f.code == c) return f.name;
  }
  return c == FailureCode::kNone ? "NONE" : "UNKNOWN";
}

TcCheck CheckTc(const uint8_t* data, size_t n, uint16_t apid) {
  TcCheck r;
  if (n < kPrimaryHeaderOctets) {
    r.silent = true;
    r.reason = "datagram of " + std::to_string(n) + " octets is shorter than a primary header (6)";
    return r;
  }
  const SpacePacketHeader h = ReadPrimaryHeader(data);
  r.request_id = RequestIdOf(data);
  if (h.apid != apid) {
    r.silent = true;
    r.reason = "APID = " + std::to_string(h.apid) + " is not this spacecraft's (" + std::to_string(apid) + ")";
    return r;
  }
  r.reason = CheckPacket(data, n, PacketType::kTelecommand, kTcSecondaryHeaderOctets, &r.code);
  if (!r.reason.empty()) return r;
  const uint8_t* s = data + kPrimaryHeaderOctets;
  r.packet.apid = h.apid;
  r.packet.sequence_count = h.sequence_count;
  r.packet.ack_flags = s[0] & 0xF;
  r.packet.service = s[1];
  r.packet.subtype = s[2];
  r.packet.source_id = static_cast<uint16_t>((s[3] << 8) | s[4]);
  r.packet.app_data.assign(s + kTcSecondaryHeaderOctets, data + n - kPacketErrorControlOctets);
  r.ok = true;
  return r;
}

TmCheck CheckTm(const uint8_t* data, size_t n) {
  TmCheck r;
  if (n < kPrimaryHeaderOctets) {
    r.reason = "datagram of " + std::to_string(n) + " octets is shorter than a primary header (6)";
    return r;
  }
  FailureCode code;
  r.reason = CheckPacket(data, n, PacketType::kTelemetry, kTmSecondaryHeaderOctets, &code);
  if (!r.reason.empty()) return r;
  const SpacePacketHeader h = ReadPrimaryHeader(data);
  OctetReader in(data + kPrimaryHeaderOctets, n - kPrimaryHeaderOctets - kPacketErrorControlOctets);
  r.packet.apid = h.apid;
  r.packet.sequence_count = h.sequence_count;
  r.packet.time_reference_status = in.U8("pus_version") & 0xF;
  r.packet.service = in.U8("service");
  r.packet.subtype = in.U8("subtype");
  r.packet.message_type_counter = in.U16("message_type_counter");
  r.packet.destination_id = in.U16("destination_id");
  r.packet.time = in.Cuc("time");
  r.packet.source_data = in.Bytes(in.remaining(), "source_data");
  r.ok = true;
  return r;
}

size_t WireOctets(WireType t) {
  switch (t) {
    case WireType::kUint8:
    case WireType::kInt8: return 1;
    case WireType::kUint16: return 2;
    case WireType::kUint32: return 4;
    case WireType::kFloat64: return 8;
    case WireType::kCuc: return kCucOctets;
    case WireType::kText: return 0;
  }
  return 0;
}

const char* WireTypeName(WireType t) {
  switch (t) {
    case WireType::kUint8: return "uint8 (PTC 3, PFC 4)";
    case WireType::kInt8: return "int8 (PTC 4, PFC 4)";
    case WireType::kUint16: return "uint16 (PTC 3, PFC 12)";
    case WireType::kUint32: return "uint32 (PTC 3, PFC 14)";
    case WireType::kFloat64: return "float64 (PTC 5, PFC 2)";
    case WireType::kCuc: return "CUC 4+2 (PTC 9, PFC 18)";
    case WireType::kText: return "text: length (uint8) + ASCII";
  }
  return "?";
}

uint8_t SubtypeOfCommand(int32_t command) { return static_cast<uint8_t>(command + 1); }

int32_t CommandOfSubtype(uint8_t subtype) {
  const int32_t command = static_cast<int32_t>(subtype) - 1;
  return FindTelecommand(command) ? command : -1;
}

const std::vector<PusPacketDefinition>& PusPackets() {
  static const std::vector<PusPacketDefinition> all = [] {
    const std::vector<PusField> request_id = {{"request_id", WireType::kUint32, ""}};
    const std::vector<PusField> failure = {{"request_id", WireType::kUint32, ""},
                                           {"failure_code", WireType::kUint16, ""},
                                           {"failure_text", WireType::kText, ""}};
    std::vector<PusPacketDefinition> v = {
        {true, 17, 1, "TC(17,1) perform an are-you-alive connection test", {}, ""},
        {true, 11, 4, "TC(11,4) insert activities into the time-based schedule", {{"N", WireType::kUint16, ""}},
         "N times: release time (CUC 4+2), a complete TC packet (its own primary header and packet error control)"},
        {true, 11, 1, "TC(11,1) enable the time-based schedule execution function", {}, ""},
        {true, 11, 2, "TC(11,2) disable the time-based schedule execution function", {}, ""},
        {true, 11, 3, "TC(11,3) reset the time-based schedule (delete every activity)", {}, ""},
        {true, 11, 9, "TC(11,9) detail-report all time-based scheduled activities", {}, ""},
        {false, 1, 1, "TM(1,1) successful acceptance verification report", request_id, ""},
        {false, 1, 2, "TM(1,2) failed acceptance verification report", failure, ""},
        {false, 1, 3, "TM(1,3) successful start of execution verification report", request_id, ""},
        {false, 1, 4, "TM(1,4) failed start of execution verification report", failure, ""},
        {false, 1, 7, "TM(1,7) successful completion of execution verification report", request_id, ""},
        {false, 1, 8, "TM(1,8) failed completion of execution verification report", failure, ""},
        {false, 17, 2, "TM(17,2) are-you-alive connection test report", {}, ""},
        {false, 11, 10, "TM(11,10) time-based schedule detail report", {{"N", WireType::kUint16, ""}},
         "N times: release time (CUC 4+2), the activity's TC packet"},
        {false, 3, 25, "TM(3,25) housekeeping parameter report", {{"structure_id", WireType::kUint16, ""}},
         "the structure's parameters (the mission database lists each structure)"},
        {false, 5, 1, "TM(5,1) informative event report", {{"event_id", WireType::kUint16, ""}}, "the event's auxiliary data"},
        {false, 5, 2, "TM(5,2) low severity anomaly report", {{"event_id", WireType::kUint16, ""}}, "the event's auxiliary data"},
        {false, 5, 3, "TM(5,3) medium severity anomaly report", {{"event_id", WireType::kUint16, ""}}, "the event's auxiliary data"},
        {false, 5, 4, "TM(5,4) high severity anomaly report", {{"event_id", WireType::kUint16, ""}}, "the event's auxiliary data"},
    };
    for (const TcDefinition& d : TelecommandDictionary()) {
      PusPacketDefinition p;
      p.telecommand = true;
      p.service = kServiceSpacecraft;
      p.subtype = SubtypeOfCommand(static_cast<int32_t>(d.command));
      p.name = "TC(128," + std::to_string(p.subtype) + ") " + d.name + ": " + d.summary;
      p.command = static_cast<int32_t>(d.command);
      for (const TcArgument& a : d.args) p.fields.push_back({FieldName(a.name), WireTypeOf(a), a.unit, a.min, a.max});
      v.push_back(p);
    }
    return v;
  }();
  return all;
}

std::string PacketName(const PusPacketDefinition& p) {
  return std::string(p.telecommand ? "TC_" : "TM_") + std::to_string(p.service) + "_" + std::to_string(p.subtype);
}

const PusPacketDefinition* FindPusPacket(bool telecommand, uint8_t service, uint8_t subtype) {
  for (const auto& p : PusPackets()) {
    if (p.telecommand == telecommand && p.service == service && p.subtype == subtype) return &p;
  }
  return nullptr;
}

std::vector<uint8_t> EncodeCommandData(const TcFrame& f) {
  const TcDefinition* d = FindTelecommand(f.command);
  if (!d) throw std::invalid_argument("command = " + std::to_string(f.command) + " is not a known telecommand");
  if (f.args.size() != d->args.size()) {
    throw std::invalid_argument(std::string(d->name) + ": " + std::to_string(f.args.size()) + " args given, " +
                                std::to_string(d->args.size()) + " expected");
  }
  OctetWriter w;
  for (size_t i = 0; i < f.args.size(); ++i) {
    const WireType t = WireTypeOf(d->args[i]);
    const double v = f.args[i];
    if (t != WireType::kFloat64) {
      const double lo = t == WireType::kInt8 ? -128 : 0, hi = t == WireType::kUint8 ? 255 : t == WireType::kInt8 ? 127 : 65535;
      if (!(v >= lo && v <= hi) || v != std::floor(v)) {
        throw std::invalid_argument(std::string(d->name) + " args[" + std::to_string(i) + "] (" + d->args[i].name + ") = " +
                                    std::to_string(v) + " is not an integer its " + WireTypeName(t) + " can carry");
      }
    }
    switch (t) {
      case WireType::kUint8: w.U8(static_cast<uint8_t>(v)); break;
      case WireType::kInt8: w.I8(static_cast<int8_t>(v)); break;
      case WireType::kUint16: w.U16(static_cast<uint16_t>(v)); break;
      default: w.F64(v); break;
    }
  }
  return w.bytes();
}

CommandDecode DecodeCommandData(uint8_t subtype, const std::vector<uint8_t>& app_data) {
  CommandDecode r;
  const int32_t command = CommandOfSubtype(subtype);
  if (command < 0) {
    r.code = FailureCode::kUnknownService;
    r.reason = "TC(128," + std::to_string(subtype) + ") is not a telecommand of the dictionary (subtypes 1.." +
               std::to_string(TelecommandDictionary().size()) + ")";
    return r;
  }
  const TcDefinition& d = *FindTelecommand(command);
  size_t expected = 0;
  for (const TcArgument& a : d.args) expected += WireOctets(WireTypeOf(a));
  if (app_data.size() != expected) {
    r.code = FailureCode::kApplicationData;
    r.reason = "TC(128," + std::to_string(subtype) + ") " + d.name + ": " + std::to_string(app_data.size()) +
               " octets of application data, " + std::to_string(expected) + " expected";
    return r;
  }
  OctetReader in(app_data.data(), app_data.size());
  r.frame.command = command;
  for (const TcArgument& a : d.args) {
    switch (WireTypeOf(a)) {
      case WireType::kUint8: r.frame.args.push_back(in.U8(a.name)); break;
      case WireType::kInt8: r.frame.args.push_back(in.I8(a.name)); break;
      case WireType::kUint16: r.frame.args.push_back(in.U16(a.name)); break;
      default: r.frame.args.push_back(in.F64(a.name)); break;
    }
  }
  const std::string why = CheckArguments(r.frame);
  if (!why.empty()) {
    r.code = FailureCode::kArgumentRange;
    r.reason = std::string(d.name) + " " + why;
  }
  return r;
}

std::vector<uint8_t> EncodeActivities(const std::vector<ScheduledActivity>& a) {
  if (a.size() > 65535) throw std::invalid_argument("TC(11,4): " + std::to_string(a.size()) + " activities, at most 65,535");
  OctetWriter w;
  w.U16(static_cast<uint16_t>(a.size()));
  for (const auto& x : a) {
    w.Cuc(x.release_time);
    w.Bytes(x.packet.data(), x.packet.size());
  }
  return w.bytes();
}

ActivitiesDecode DecodeActivities(const std::vector<uint8_t>& data) {
  ActivitiesDecode r;
  OctetReader in(data.data(), data.size());
  const uint16_t n = in.U16("N");
  auto fail = [&](const std::string& why) {
    r.code = FailureCode::kApplicationData;
    r.reason = why;
    r.activities.clear();
    return r;
  };
  if (in.failed()) return fail("TC(11,4): no N (2 octets) in " + std::to_string(data.size()) + " octets of application data");
  for (uint16_t i = 0; i < n; ++i) {
    const std::string which = "activity " + std::to_string(i + 1) + " of " + std::to_string(n);
    ScheduledActivity a;
    a.release_time = in.Cuc("release_time");
    if (in.failed() || in.remaining() < kPrimaryHeaderOctets) {
      return fail("TC(11,4) " + which + ": the data ends before its release time and primary header");
    }
    const SpacePacketHeader h = ReadPrimaryHeader(data.data() + in.position());
    const size_t octets = kPrimaryHeaderOctets + static_cast<size_t>(h.data_length) + 1;
    if (octets > in.remaining()) {
      return fail("TC(11,4) " + which + ": its packet data length says " + std::to_string(octets) + " octets, " +
                  std::to_string(in.remaining()) + " remain");
    }
    a.packet = in.Bytes(octets, "packet");
    r.activities.push_back(std::move(a));
  }
  if (in.remaining() != 0) {
    return fail("TC(11,4): " + std::to_string(in.remaining()) + " octets after the " + std::to_string(n) + " activities N declares");
  }
  return r;
}

std::vector<ActivityUplink> EncodeActivityUplinks(const std::vector<TcFrame>& frames, uint16_t apid, uint16_t source_id,
                                                  uint16_t* sequence_count, const std::function<double(int64_t)>& tai_of,
                                                  uint8_t activity_flags, size_t per_packet) {
  if (per_packet == 0 || per_packet > 65535) throw std::invalid_argument("per_packet = " + std::to_string(per_packet) + " is not 1..65,535");
  std::vector<ActivityUplink> out;
  std::vector<ScheduledActivity> acts;
  ActivityUplink cur;
  auto next = [&] {
    const uint16_t c = *sequence_count;
    *sequence_count = static_cast<uint16_t>((c + 1) % kSequenceCountModulo);
    return c;
  };
  auto flush = [&] {
    if (acts.empty()) return;
    TcPacket p;
    p.apid = apid;
    p.sequence_count = next();
    p.ack_flags = kAckAcceptance | kAckCompletion;
    p.service = kServiceScheduling;
    p.subtype = 4;
    p.source_id = source_id;
    p.app_data = EncodeActivities(acts);
    cur.packet = EncodeTc(p);
    cur.request_id = RequestIdOf(cur.packet.data());
    out.push_back(std::move(cur));
    cur = ActivityUplink{};
    acts.clear();
  };
  for (size_t i = 0; i < frames.size(); ++i) {
    const TcFrame& f = frames[i];
    TcPacket p;
    p.apid = apid;
    p.sequence_count = next();
    p.ack_flags = activity_flags;
    p.service = kServiceSpacecraft;
    p.subtype = SubtypeOfCommand(f.command);
    p.source_id = source_id;
    p.app_data = EncodeCommandData(f);
    acts.push_back({CucFromSeconds(tai_of(f.exec_time_ns)), EncodeTc(p)});
    cur.activity_requests.push_back(RequestIdOf(acts.back().packet.data()));
    cur.frames.push_back(i);
    if (acts.size() == per_packet) flush();
  }
  flush();
  return out;
}

const std::vector<HousekeepingStructure>& HousekeepingStructures() {
  static const std::vector<HousekeepingStructure> all = {
      {1,
       "orbit_fsw",
       {{"p_NB_N_0", "p_NB_N[0]", "m"}, {"p_NB_N_1", "p_NB_N[1]", "m"}, {"p_NB_N_2", "p_NB_N[2]", "m"},
        {"v_NB_N_0", "v_NB_N[0]", "m/s"}, {"v_NB_N_1", "v_NB_N[1]", "m/s"}, {"v_NB_N_2", "v_NB_N[2]", "m/s"},
        {"fix_valid", "fix_valid", ""}, {"propellant_mass", "propellant_mass", "kg"}, {"mode", "mode", ""},
        {"burn_axis", "burn_axis", ""}, {"tc_accepted", "tc_accepted", ""}, {"tc_rejected", "tc_rejected", ""},
        {"tc_executed", "tc_executed", ""}, {"tc_execution_failures", "tc_execution_failures", ""},
        {"tc_pending", "tc_pending", ""}, {"tc_last_sequence", "tc_last_sequence", ""},
        {"burns_started", "burns_started", ""}}},
      {kStructureDeviceHealth, "device_health", [] {
         std::vector<HousekeepingParameter> v;
         for (const std::string& k : HealthStructureDeviceKinds()) v.push_back({k + "_health", "link.health." + k, ""});
         return v;
       }()},
      {kStructureSchedule,
       "schedule",
       {{"release_enabled", "link.schedule.release_enabled", ""}, {"activities", "link.schedule.activities", ""},
        {"capacity", "link.schedule.capacity", ""}, {"inserted", "link.schedule.inserted", ""},
        {"released", "link.schedule.released", ""}, {"not_released", "link.schedule.not_released", ""},
        {"deleted", "link.schedule.deleted", ""}, {"next_release", "link.schedule.next_release", "s"}}},
  };
  return all;
}

const std::vector<std::string>& HealthStructureDeviceKinds() {
  static const std::vector<std::string> all = {"magnetometer", "attitude_sensor", "gnss", "magnetorquer",
                                               "solar_array_drive", "cmg", "thruster"};
  return all;
}

const std::vector<EventDefinition>& EventDefinitions() {
  static const std::vector<EventDefinition> all = {
      {kEventTcExecuted, 1, "TC_EXECUTED", "a telecommand was executed on board at its time"},
      {kEventTcRefused, 2, "TC_REFUSED", "a telecommand was refused (the failure code and text say why)"},
      {kEventTcExecutionFailed, 3, "TC_EXECUTION_FAILED", "a telecommand accepted on board could not be executed"},
      {kEventModeChanged, 1, "MODE_CHANGED", "the orbit FSW's mode changed (the text says from and to)"},
      {kEventBurnStarted, 1, "BURN_STARTED", "a thruster burn started (the FSW's burn count rose)"},
      {kEventBurnEnded, 1, "BURN_ENDED", "the FSW left its burning mode"},
      {kEventDeviceRecovered, 1, "DEVICE_RECOVERED", "a device's health became NOMINAL again (the text names it)"},
      {kEventDeviceDegraded, 3, "DEVICE_DEGRADED", "a device's health became OFF, STUCK, BIASED or NOISY (the text names it and its health)"},
      {kEventDeviceFailed, 4, "DEVICE_FAILED", "a device failed for good (HEALTH_FAILED; the text names it)"},
      {kEventActivityNotReleased, 2, "ACTIVITY_NOT_RELEASED",
       "a time-tagged activity's release time came while release was disabled: it was deleted, not released"},
      {kEventScheduleReleaseEnabled, 1, "SCHEDULE_RELEASE_ENABLED", "TC(11,1) enabled the time-based schedule's release"},
      {kEventScheduleReleaseDisabled, 1, "SCHEDULE_RELEASE_DISABLED", "TC(11,2) disabled the time-based schedule's release"},
      {kEventScheduleReset, 1, "SCHEDULE_RESET", "TC(11,3) deleted every activity of the time-based schedule (the text counts them)"},
      {kEventTcWaitingForContact, 2, "TC_WAITING_FOR_CONTACT",
       "the ground station holds a telecommand until the spacecraft's next contact (the ground segment's report)"},
      {kEventContactAcquired, 1, "CONTACT_ACQUIRED", "the spacecraft rose above the site's mask: TM and TC flow (the text gives the elevation)"},
      {kEventContactLost, 1, "CONTACT_LOST", "the spacecraft set below the site's mask: TM is stored on board until the next contact"},
  };
  return all;
}

const EventDefinition* FindEvent(uint16_t id) {
  for (const auto& e : EventDefinitions()) {
    if (e.id == id) return &e;
  }
  return nullptr;
}

std::vector<uint8_t> EventData(uint16_t event_id, uint32_t request_id, FailureCode code, const std::string& text) {
  OctetWriter w;
  w.U16(event_id);
  w.U32(request_id);
  w.U16(static_cast<uint16_t>(code));
  w.Text(text);
  return w.bytes();
}

double TaiSecondsOf(int64_t unix_ns, int leap_seconds) {
  return kUnixEpochInTai1958 + leap_seconds + static_cast<double>(unix_ns / 1000000000) +
         static_cast<double>(unix_ns % 1000000000) * 1e-9;
}

std::vector<uint8_t> VerificationData(uint32_t request_id, FailureCode code, const std::string& text) {
  OctetWriter w;
  w.U32(request_id);
  if (code != FailureCode::kNone) {
    w.U16(static_cast<uint16_t>(code));
    w.Text(text);
  }
  return w.bytes();
}

namespace {
std::string RequestText(uint32_t id) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "request 0x%08x (APID %u, sequence %u)", id, ApidOfRequest(id), SequenceCountOfRequest(id));
  return buf;
}
std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}
}  // namespace

std::string DescribeTm(const TmPacket& p) {
  const PusPacketDefinition* d = FindPusPacket(false, p.service, p.subtype);
  std::string s = d ? d->name : "TM(" + std::to_string(p.service) + "," + std::to_string(p.subtype) + ") (not in the table)";
  OctetReader in(p.source_data.data(), p.source_data.size());
  std::string body;
  if (p.service == kServiceVerification) {
    body = RequestText(in.U32("request_id"));
    if (p.subtype % 2 == 0) {
      const FailureCode c = static_cast<FailureCode>(in.U16("failure_code"));
      body += ": " + std::string(FailureCodeName(c)) + " (" + std::to_string(static_cast<int>(c)) + "): " + in.Text("failure_text");
    }
  } else if (p.service == kServiceEvent) {
    const uint16_t id = in.U16("event_id");
    const uint32_t request = in.U32("request_id");
    const FailureCode c = static_cast<FailureCode>(in.U16("failure_code"));
    const std::string text = in.Text("text");
    const EventDefinition* e = FindEvent(id);
    const char* name = e ? e->name : "UNKNOWN_EVENT";
    body = std::string(name) + (request ? ", " + RequestText(request) : "") +
           (c == FailureCode::kNone ? "" : std::string(", ") + FailureCodeName(c)) + (text.empty() ? "" : ": " + text);
  } else if (p.service == kServiceHousekeeping && p.subtype == 25) {
    const uint16_t id = in.U16("structure_id");
    const HousekeepingStructure* h = nullptr;
    for (const auto& x : HousekeepingStructures()) {
      if (x.id == id) h = &x;
    }
    if (!h) {
      body = "structure " + std::to_string(id) + " (unknown)";
    } else {
      body = "structure " + std::to_string(id) + " " + h->name + ":";
      for (const auto& q : h->parameters) body += " " + q.name + "=" + Num(in.F64(q.name.c_str()));
    }
  } else if (p.service == kServiceScheduling && p.subtype == 10) {
    const ActivitiesDecode a = DecodeActivities(p.source_data);
    if (a.code != FailureCode::kNone) {
      body = "undecodable: " + a.reason;
    } else {
      body = std::to_string(a.activities.size()) + " activities";
      for (const auto& x : a.activities) {
        const TcCheck c = CheckTc(x.packet.data(), x.packet.size(), ReadPrimaryHeader(x.packet.data()).apid);
        body += "; at " + Num(SecondsFromCuc(x.release_time)) + " s TAI: ";
        if (!c.ok) {
          body += "bad packet (" + c.reason + ")";
        } else {
          const PusPacketDefinition* t = FindPusPacket(true, c.packet.service, c.packet.subtype);
          body += t ? t->name.substr(0, t->name.find(':')) : "TC(" + std::to_string(c.packet.service) + "," + std::to_string(c.packet.subtype) + ")";
        }
      }
    }
    in = OctetReader(nullptr, 0);
  }
  if (in.failed()) body += " [source data ends before " + std::string(in.failed_field()) + "]";
  char head[96];
  std::snprintf(head, sizeof head, "t = %.3f s TAI, APID %u, sequence %u, counter %u: ", SecondsFromCuc(p.time), p.apid,
                p.sequence_count, p.message_type_counter);
  return head + s + (body.empty() ? "" : " | " + body);
}

}  // namespace satsim::link
