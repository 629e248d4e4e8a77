// The telecommand frame as it travels from the ground to the spacecraft (the IDL's Telecommand carries
// these fields): the command dictionary's ids, the frame, and its CRC-32. The wire format that the ground
// station (which builds frames) and the flight software (which checks them) share; no DDS, no FSW.
//   crc32  CRC-32 (zlib's, IEEE 802.3) over sequence_number, command, exec_time_ns (little-endian u32, i32,
//          i64) and the args (little-endian IEEE doubles).
#pragma once

#include <cstdint>
#include <vector>

namespace satsim::link {

enum class TcCommand : int32_t {
  kNoop = 0, kSetMode = 1, kSetAttitude = 2, kBurnAttitude = 3, kThrusterOn = 4, kThrusterOff = 5, kDeviceFailure = 6
};

struct TcFrame {
  uint32_t sequence_number = 0;
  int32_t command = 0;
  int64_t exec_time_ns = 0;
  std::vector<double> args;
  uint32_t crc32 = 0;
};

// The CRC-32 a frame must carry.
uint32_t TelecommandCrc32(const TcFrame& f);
const char* TcName(int32_t command);   // "THRUSTER_ON", ... or "UNKNOWN"

}  // namespace satsim::link
