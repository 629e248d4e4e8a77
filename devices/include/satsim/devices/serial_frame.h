// Framed binary serial protocol of the (fake) magnetometer hardware, as a real unit's ICD would give it.
// One frame on the byte stream:
//   0xA5 0x5A | type (u8) | length (u8, payload bytes) | payload | CRC-16/CCITT-FALSE (u16 LE) over type..payload
// All multi-byte fields little-endian. Frame types:
//   0x10 STIMULUS  (simulator -> unit: the field the Helmholtz cage applies)
//        seq u32 | sim_time_ns i64 | b_B[3] f64 [T]                                    (36 bytes)
//   0x01 MEASUREMENT (unit -> simulator)
//        seq u32 | counts[3] i32 (LSB = lsb_nT, body axes) | status u8 (bit0 valid, bit1 saturated) (17 bytes)
// The decoder resynchronises on the sync bytes after garbage and counts CRC and length errors.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

namespace satsim::devices::serial_frame {

inline constexpr uint8_t kSync0 = 0xA5, kSync1 = 0x5A;
inline constexpr uint8_t kStimulus = 0x10, kMeasurement = 0x01;

struct Frame {
  uint8_t type = 0;
  std::vector<uint8_t> payload;
};

uint16_t Crc16Ccitt(const uint8_t* data, size_t n);
std::vector<uint8_t> Encode(const Frame& f);

class Decoder {
 public:
  void Feed(const uint8_t* data, size_t n);
  std::optional<Frame> Next();
  uint64_t crc_errors() const { return crc_errors_; }
  uint64_t bytes_skipped() const { return skipped_; }

 private:
  std::deque<uint8_t> buf_;
  uint64_t crc_errors_ = 0, skipped_ = 0;
};

struct Stimulus {
  uint32_t seq = 0;
  int64_t sim_time_ns = 0;
  Eigen::Vector3d b_B = Eigen::Vector3d::Zero();
};
struct Measurement {
  uint32_t seq = 0;
  int32_t counts[3] = {0, 0, 0};
  uint8_t status = 0;
};

Frame EncodeStimulus(const Stimulus& s);
std::optional<Stimulus> DecodeStimulus(const Frame& f);
Frame EncodeMeasurement(const Measurement& m);
std::optional<Measurement> DecodeMeasurement(const Frame& f);

}  // namespace satsim::devices::serial_frame
