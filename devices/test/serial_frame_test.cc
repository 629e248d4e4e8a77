#include "satsim/devices/serial_frame.h"

#include <gtest/gtest.h>

using namespace satsim::devices::serial_frame;

TEST(SerialFrame, Crc16CcittKnownValue) {
  const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(Crc16Ccitt(check, sizeof check), 0x29B1);   // the CRC-16/CCITT-FALSE check value
}

TEST(SerialFrame, RoundTripThroughGarbageAndCorruption) {
  Measurement m;
  m.seq = 42;
  m.counts[0] = -12345;
  m.counts[1] = 7;
  m.counts[2] = 2000000;
  m.status = 1;
  Stimulus s;
  s.seq = 3;
  s.sim_time_ns = 123456789012;
  s.b_B = Eigen::Vector3d(1e-5, -2e-5, 3.5e-5);
  std::vector<uint8_t> stream = {0x00, 0xA5, 0x13, 0x5A};   // garbage, including a false sync
  auto a = Encode(EncodeMeasurement(m));
  auto bad = a;
  bad[6] ^= 0xFF;   // corrupt a payload byte: the CRC catches it
  auto b = Encode(EncodeStimulus(s));
  stream.insert(stream.end(), bad.begin(), bad.end());
  stream.insert(stream.end(), a.begin(), a.end());
  stream.insert(stream.end(), b.begin(), b.end());
  Decoder d;
  // Byte by byte, as a serial line delivers them.
  std::vector<Frame> got;
  for (uint8_t byte : stream) {
    d.Feed(&byte, 1);
    while (auto f = d.Next()) got.push_back(*f);
  }
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(d.crc_errors(), 1u);
  const auto m2 = DecodeMeasurement(got[0]);
  ASSERT_TRUE(m2);
  EXPECT_EQ(m2->seq, 42u);
  EXPECT_EQ(m2->counts[0], -12345);
  EXPECT_EQ(m2->counts[2], 2000000);
  EXPECT_EQ(m2->status, 1);
  const auto s2 = DecodeStimulus(got[1]);
  ASSERT_TRUE(s2);
  EXPECT_EQ(s2->sim_time_ns, s.sim_time_ns);
  EXPECT_EQ(s2->b_B, s.b_B);
  EXPECT_FALSE(DecodeStimulus(got[0]));   // wrong type is refused, not misread
}
