#include "satsim/devices/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace satsim::devices {

namespace {

speed_t BaudConstant(int baud) {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    case 4000000: return B4000000;
    default: return B0;
  }
}

std::string Errno(const std::string& what) { return what + ": " + std::strerror(errno); }

void SetRaw(int fd, const SerialSettings* s, const std::string& name) {
  termios t{};
  if (::tcgetattr(fd, &t) != 0) throw std::runtime_error(Errno(name + " is not a terminal (tcgetattr)"));
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;   // no modem control lines, receiver on
  if (s) {
    const speed_t speed = BaudConstant(s->baud);
    if (speed == B0) throw std::invalid_argument(name + ": baud " + std::to_string(s->baud) + " is not a termios rate");
    if (::cfsetispeed(&t, speed) != 0 || ::cfsetospeed(&t, speed) != 0) throw std::runtime_error(Errno(name + ": cfsetspeed"));
    t.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS);
    t.c_cflag |= s->data_bits == 5 ? CS5 : s->data_bits == 6 ? CS6 : s->data_bits == 7 ? CS7 : CS8;
    if (s->parity != 'N') t.c_cflag |= PARENB | (s->parity == 'O' ? PARODD : 0);
    if (s->stop_bits == 2) t.c_cflag |= CSTOPB;
  }
  t.c_cc[VMIN] = 0;   // (reads wait in poll, not in the driver)
  t.c_cc[VTIME] = 0;
  if (::tcsetattr(fd, TCSANOW, &t) != 0) throw std::runtime_error(Errno(name + ": tcsetattr"));
  ::tcflush(fd, TCIOFLUSH);   // nothing left over from before the line was ours
}

}  // namespace

bool SupportedBaud(int baud) { return BaudConstant(baud) != B0; }

SerialSettings ParseFraming(const std::string& framing, int baud) {
  const std::string allowed = " (data bits 5..8, parity N, E or O, stop bits 1 or 2: e.g. 8N1, 7E1)";
  if (framing.size() != 3 || framing[0] < '5' || framing[0] > '8' ||
      (framing[1] != 'N' && framing[1] != 'E' && framing[1] != 'O') || (framing[2] != '1' && framing[2] != '2')) {
    throw std::invalid_argument("framing '" + framing + "' is not one" + allowed);
  }
  if (!SupportedBaud(baud)) {
    throw std::invalid_argument("baud " + std::to_string(baud) +
                                " is not a termios rate (1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400, "
                                "460800, 500000, 921600, 1000000, 1500000, 2000000, 3000000, 4000000)");
  }
  return {baud, framing[0] - '0', framing[1], framing[2] - '0'};
}

SerialPort SerialPort::Open(const std::string& path, const SerialSettings& s) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(Errno("cannot open the serial line " + path));
  SerialPort port(fd, path);
  SetRaw(fd, &s, path);
  return port;
}

SerialPort SerialPort::Adopt(int fd, const std::string& name) {
  SerialPort port(fd, name);
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0) throw std::runtime_error(Errno(name + ": fcntl"));
  if (::isatty(fd)) SetRaw(fd, nullptr, name);
  struct stat st{};
  port.socket_ = ::fstat(fd, &st) == 0 && S_ISSOCK(st.st_mode);
  return port;
}

SerialPort::SerialPort(SerialPort&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)), socket_(o.socket_), name_(std::move(o.name_)) {}
SerialPort& SerialPort::operator=(SerialPort&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
    socket_ = o.socket_;
    name_ = std::move(o.name_);
  }
  return *this;
}
SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

size_t SerialPort::Read(uint8_t* buf, size_t n, int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready < 0) {
    if (errno == EINTR) return 0;
    throw std::runtime_error(Errno(name_ + ": poll"));
  }
  if (ready == 0) return 0;
  const ssize_t got = ::read(fd_, buf, n);
  if (got > 0) return static_cast<size_t>(got);
  if (got < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  if (got == 0 || errno == EIO) throw std::runtime_error(name_ + ": the line hung up (the other end closed it)");
  throw std::runtime_error(Errno(name_ + ": read"));
}

void SerialPort::WriteAll(const uint8_t* data, size_t n, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  size_t done = 0;
  while (done < n) {
    const ssize_t w = socket_ ? ::send(fd_, data + done, n - done, MSG_NOSIGNAL) : ::write(fd_, data + done, n - done);
    if (w > 0) {
      done += static_cast<size_t>(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EINTR) {
      throw std::runtime_error(errno == EIO || errno == EPIPE ? name_ + ": the line hung up (the other end closed it)" : Errno(name_ + ": write"));
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      throw std::runtime_error(name_ + ": " + std::to_string(n - done) + " of " + std::to_string(n) +
                               " bytes not written within " + std::to_string(timeout_ms) + " ms (the line is stalled)");
    }
    pollfd p{fd_, POLLOUT, 0};
    ::poll(&p, 1, static_cast<int>(left.count()));
  }
}

PtyPair OpenPtyPair() {
  int controller = -1, terminal = -1;
  char name[128] = {0};
  termios raw{};
  ::cfmakeraw(&raw);
  if (::openpty(&controller, &terminal, name, &raw, nullptr) != 0) throw std::runtime_error(Errno("openpty"));
  ::fcntl(controller, F_SETFD, FD_CLOEXEC);
  ::fcntl(terminal, F_SETFD, FD_CLOEXEC);
  PtyPair p;
  p.controller = SerialPort::Adopt(controller, std::string("pty controller of ") + name);
  p.terminal_fd = terminal;
  p.terminal_path = name;
  return p;
}

}  // namespace satsim::devices
