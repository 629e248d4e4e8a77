// A serial line as a real unit's USB-serial adapter presents it (a tty), opened with termios: raw mode
// (no echo, no line editing, no character translation), the baud rate and framing the unit's ICD gives,
// reads with a timeout. Also a pseudo-terminal pair (openpty), the stand-in for the cable in tests and for a
// fake unit: the unit's program holds the controller side, the simulator opens the terminal's path as it
// would /dev/ttyUSB0. POSIX only; no DDS.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace satsim::devices {

struct SerialSettings {
  int baud = 115200;    // one of the POSIX rates 1200 .. 4000000
  int data_bits = 8;    // 5..8
  char parity = 'N';    // N, E or O
  int stop_bits = 1;    // 1 or 2
};

// "8N1", "7E1", "8N2": throws std::invalid_argument naming the text and what is allowed.
SerialSettings ParseFraming(const std::string& framing, int baud);
// Whether a baud rate is one termios can set (B1200 .. B4000000).
bool SupportedBaud(int baud);

class SerialPort {
 public:
  SerialPort() = default;
  // Opens `path` (a tty) read-write, non-blocking, close-on-exec, without making it the controlling
  // terminal, and sets raw mode with `s`. Throws std::runtime_error naming the path and the reason.
  static SerialPort Open(const std::string& path, const SerialSettings& s);
  // Takes ownership of an open descriptor (a pty's controller side, a socket pair's end); raw mode when it is a
  // terminal.
  static SerialPort Adopt(int fd, const std::string& name);
  SerialPort(SerialPort&& o) noexcept;
  SerialPort& operator=(SerialPort&& o) noexcept;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  ~SerialPort();

  bool is_open() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  const std::string& name() const { return name_; }
  // Up to n bytes, waiting at most timeout_ms for the first: > 0 bytes read, 0 timed out; throws when the line
  // is gone (hang-up, EIO) or on an error, naming the port.
  size_t Read(uint8_t* buf, size_t n, int timeout_ms);
  // All n bytes (waits while the line's buffer is full, at most timeout_ms in all; 0: not at all, what fits is
  // written); throws otherwise, saying how many bytes were not written.
  void WriteAll(const uint8_t* data, size_t n, int timeout_ms = 2000);

 private:
  SerialPort(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}
  int fd_ = -1;
  bool socket_ = false;   // (a socket pair: written with MSG_NOSIGNAL, no SIGPIPE when the unit is gone)
  std::string name_;
};

// A pseudo-terminal pair in raw mode: the controller side to serve on, and the terminal's path to give the
// simulator (e.g. through a symlink with a stable name).
struct PtyPair {
  SerialPort controller;
  int terminal_fd = -1;        // kept open by the creator until the simulator has opened the path
  std::string terminal_path;   // /dev/pts/N
};
PtyPair OpenPtyPair();

}  // namespace satsim::devices
