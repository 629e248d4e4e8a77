// The telecommand dictionary: the IDL's TelecommandId enum is its ids in its order (the one source), and
// its checks name the argument and the limit. The CRC is checked over the documented byte layout
// (telecommand_frame.h), built here by hand, against the published CRC-32 check value.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>

#include "satsim/link/telecommand_dictionary.h"

using namespace satsim::link;

TEST(TelecommandDictionary, IsTheIdlsTelecommandIdEnumInItsOrder) {
  std::ifstream f(std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/idl/satsim.idl");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string idl = ss.str();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(idl, m, std::regex(R"(enum\s+TelecommandId\s*\{([^}]*)\})")));
  std::vector<std::string> names;
  const std::string body = m[1];
  const std::regex id(R"(TC_(\w+))");
  for (std::sregex_iterator it(body.begin(), body.end(), id), end; it != end; ++it) names.push_back((*it)[1]);
  ASSERT_EQ(names.size(), TelecommandDictionary().size());
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(names[i], TelecommandDictionary()[i].name) << "TelecommandId " << i;
    EXPECT_EQ(static_cast<size_t>(TelecommandDictionary()[i].command), i);
  }
}

TEST(TelecommandDictionary, ChecksCountKindRangeAndRulesNamingTheArgument) {
  auto check = [](TcCommand c, std::vector<double> args) {
    TcFrame f;
    f.command = static_cast<int32_t>(c);
    f.args = std::move(args);
    return CheckArguments(f);
  };
  EXPECT_EQ(check(TcCommand::kNoop, {}), "");
  EXPECT_EQ(check(TcCommand::kNoop, {1}), "args of NOOP: 1 given, 0 expected");
  EXPECT_EQ(check(TcCommand::kThrusterOn, {600, 1}), "");
  EXPECT_EQ(check(TcCommand::kThrusterOn, {0, 1}), "args[0] (duration) = 0 s is out of (0, 86400]");
  EXPECT_EQ(check(TcCommand::kThrusterOn, {600, 0.5}), "args[1] (sign) = 0.5 is not +1 or -1");
  EXPECT_EQ(check(TcCommand::kThrusterOn, {NAN, 1}), "args[0] is not finite");
  EXPECT_EQ(check(TcCommand::kBurnAttitude, {5}), "args[0] (axis) = 5 is not 1 (+Y), 2 (-Y), 3 (+Z) or 4 (-Z)");
  EXPECT_EQ(check(TcCommand::kDeviceFailure, {2.5, 1}), "args[0] (device) = 2.5 is not an integer in [0, 15]");
  EXPECT_EQ(check(TcCommand::kDeviceFailure, {2, 6}), "args[1] (health) = 6 is not an integer in [0, 5]");
  EXPECT_EQ(check(TcCommand::kSetAttitude, {1, 0, 0, 0, 60}), "");
  EXPECT_EQ(check(TcCommand::kSetAttitude, {0.5, 0.5, 0, 0, 60}), "args[0..3] (q_NB) has norm 0.707107, not 1 within 1e-6");
  EXPECT_EQ(check(TcCommand::kSetAttitude, {1, 0, 0, 0, 4000}), "args[4] (slew time) = 4000 s is out of [0, 3600]");
  TcFrame unknown;
  unknown.command = 7;
  EXPECT_EQ(CheckArguments(unknown), "command = 7 is not a known telecommand (0..6)");
  EXPECT_STREQ(TcName(4), "THRUSTER_ON");
  EXPECT_STREQ(TcName(-1), "UNKNOWN");
}

TEST(TelecommandDictionary, BurnAxisCodesGoBothWays) {
  for (int c = 1; c <= 4; ++c) EXPECT_EQ(BurnAxisCode(BurnAxisName(c)), c);
  EXPECT_EQ(BurnAxisCode("+X"), 0);
  EXPECT_EQ(BurnAxisName(0), nullptr);
}

// CRC-32 (IEEE 802.3, reflected 0x04C11DB7, init and xorout 0xFFFFFFFF), bit by bit from its definition.
uint32_t ReferenceCrc32(const std::vector<uint8_t>& bytes) {
  uint32_t crc = 0xFFFFFFFFu;
  for (uint8_t b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xFFFFFFFFu;
}

TEST(TelecommandFrame, Crc32IsOverTheDocumentedLittleEndianLayout) {
  // The published check value of CRC-32: "123456789" gives 0xCBF43926 (the reference is right).
  EXPECT_EQ(ReferenceCrc32({'1', '2', '3', '4', '5', '6', '7', '8', '9'}), 0xCBF43926u);
  TcFrame f{0x01020304u, 4, 0x1122334455667788LL, {600.0, -1.0}, 0};
  std::vector<uint8_t> b = {0x04, 0x03, 0x02, 0x01, 0x04, 0x00, 0x00, 0x00,
                            0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11};
  for (double a : f.args) {
    uint64_t bits;
    std::memcpy(&bits, &a, 8);
    for (int k = 0; k < 8; ++k) b.push_back(static_cast<uint8_t>(bits >> (8 * k)));
  }
  EXPECT_EQ(TelecommandCrc32(f), ReferenceCrc32(b));
  f.args[1] = 1.0;   // one argument's sign: another CRC
  EXPECT_NE(TelecommandCrc32(f), ReferenceCrc32(b));
}
