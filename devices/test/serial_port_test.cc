// The serial line (termios) over a pseudo-terminal pair: the code path a USB-serial unit takes.
#include "satsim/devices/serial_port.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <vector>

using namespace satsim::devices;

namespace {
std::vector<uint8_t> ReadExactly(SerialPort& p, size_t n) {
  std::vector<uint8_t> out;
  uint8_t buf[256];
  for (int tries = 0; out.size() < n && tries < 100; ++tries) {
    const size_t got = p.Read(buf, sizeof buf, 50);
    out.insert(out.end(), buf, buf + got);
  }
  return out;
}
}  // namespace

// Raw mode: every byte value crosses unchanged both ways, including those a cooked terminal would act on
// (CR, NL, ^C, ^D, XON/XOFF, DEL, 0xFF).
TEST(SerialPort, RawModeCarriesEveryByteValueBothWays) {
  PtyPair pty = OpenPtyPair();
  ASSERT_FALSE(pty.terminal_path.empty());
  SerialPort line = SerialPort::Open(pty.terminal_path, ParseFraming("8N1", 115200));
  ::close(pty.terminal_fd);   // the simulator holds the terminal side now
  std::vector<uint8_t> all(256);
  for (int i = 0; i < 256; ++i) all[i] = static_cast<uint8_t>(i);
  line.WriteAll(all.data(), all.size());
  EXPECT_EQ(ReadExactly(pty.controller, all.size()), all);
  pty.controller.WriteAll(all.data(), all.size());
  EXPECT_EQ(ReadExactly(line, all.size()), all);
}

TEST(SerialPort, ReadTimesOutAndAHangUpIsAnError) {
  PtyPair pty = OpenPtyPair();
  SerialPort line = SerialPort::Open(pty.terminal_path, ParseFraming("8N1", 9600));
  ::close(pty.terminal_fd);
  uint8_t b[8];
  EXPECT_EQ(line.Read(b, sizeof b, 20), 0u);
  line = SerialPort();   // the simulator closes its end: the unit's side sees the hang-up
  EXPECT_THROW(pty.controller.Read(b, sizeof b, 200), std::runtime_error);
}

TEST(SerialPort, BadSettingsAndPathsAreNamed) {
  EXPECT_NO_THROW(ParseFraming("7E2", 4800));
  for (const char* bad : {"8X1", "9N1", "8N3", "8N", "8n1"}) {
    try {
      ParseFraming(bad, 115200);
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ParseFraming("8N1", 12345), std::invalid_argument);
  EXPECT_FALSE(SupportedBaud(0));
  EXPECT_TRUE(SupportedBaud(921600));
  try {
    SerialPort::Open("/nonexistent/ttyUSB7", SerialSettings{});
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/ttyUSB7"), std::string::npos);
  }
  EXPECT_THROW(SerialPort::Open("/dev/null", SerialSettings{}), std::runtime_error);   // not a terminal
}
