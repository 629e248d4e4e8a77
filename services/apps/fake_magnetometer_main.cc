// satsim-fake-magnetometer: a stand-in for a real three-axis magnetometer on a serial line. It reads
// STIMULUS frames (the field applied to it) and answers each with a MEASUREMENT frame in its own units
// (counts of --lsb-nT), with its own noise and range. Protocol: devices/serial_frame.h. It knows nothing
// of DDS or of satsim's topics. Its line: stdin/stdout (the bridge's socket pair, by default), a serial
// port (--tty PATH, termios raw), or a pseudo-terminal it creates (--pty LINK: LINK becomes a symlink to
// the terminal, which the bridge opens as it would /dev/ttyUSB0; the unit holds the controller side).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "satsim/devices/magnetometer.h"
#include "satsim/devices/serial_frame.h"
#include "satsim/devices/serial_port.h"

namespace serial_frame = satsim::devices::serial_frame;
using satsim::devices::SerialPort;

namespace {
volatile sig_atomic_t g_stop = 0;
void OnStop(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fake magnetometer hardware: framed serial protocol on stdin/stdout, a tty or a pty"};
  double noise_nT = 20, lsb_nT = 1, range_nT = 100000;
  uint64_t seed = 1;
  std::string tty, pty_link, framing = "8N1";
  int baud = 115200;
  app.add_option("--noise-nT", noise_nT, "white noise per axis, 1 sigma [nT]");
  app.add_option("--lsb-nT", lsb_nT, "one count [nT]");
  app.add_option("--range-nT", range_nT, "full scale per axis [nT]");
  app.add_option("--seed", seed, "noise seed");
  auto* tty_opt = app.add_option("--tty", tty, "serve on this serial line (termios raw) instead of stdin/stdout");
  app.add_option("--pty", pty_link, "create a pseudo-terminal and make this path a symlink to it; serve on it")
      ->excludes(tty_opt);
  app.add_option("--baud", baud, "--tty: baud rate");
  app.add_option("--framing", framing, "--tty: data bits, parity, stop bits (8N1)");
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGTERM, OnStop);
  std::signal(SIGINT, OnStop);
  satsim::devices::MagnetometerConfig c;
  c.noise_sigma = noise_nT * 1e-9;
  c.range = range_nT * 1e-9;
  c.seed = seed;
  satsim::devices::Magnetometer sensor(c);
  std::optional<SerialPort> line;
  int terminal_fd = -1;   // (--pty) held until the simulator has the terminal open
  try {
    if (!tty.empty()) {
      line.emplace(SerialPort::Open(tty, satsim::devices::ParseFraming(framing, baud)));
    } else if (!pty_link.empty()) {
      satsim::devices::PtyPair pty = satsim::devices::OpenPtyPair();
      std::error_code ec;
      std::filesystem::remove(pty_link, ec);
      std::filesystem::create_symlink(pty.terminal_path, pty_link, ec);
      if (ec) throw std::runtime_error("cannot make " + pty_link + " a link to " + pty.terminal_path + ": " + ec.message());
      line.emplace(std::move(pty.controller));
      terminal_fd = pty.terminal_fd;
      std::fprintf(stderr, "satsim-fake-magnetometer: serving on %s (link %s)\n", pty.terminal_path.c_str(),
                   pty_link.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim-fake-magnetometer: %s\n", e.what());
    return 2;
  }
  serial_frame::Decoder decoder;
  uint8_t buf[512];
  uint64_t answered = 0;
  int rc = 0;
  while (!g_stop) {
    size_t n = 0;
    if (line) {
      try {
        n = line->Read(buf, sizeof buf, 200);
      } catch (const std::exception&) {
        break;   // the simulator closed the line: power off
      }
      if (n == 0) continue;
    } else {
      const ssize_t got = ::read(0, buf, sizeof buf);
      if (got <= 0) break;   // the link closed: power off
      n = static_cast<size_t>(got);
    }
    if (terminal_fd >= 0) {   // the simulator has the terminal: its close is now the line's hang-up
      ::close(terminal_fd);
      terminal_fd = -1;
    }
    decoder.Feed(buf, n);
    while (auto f = decoder.Next()) {
      const auto st = serial_frame::DecodeStimulus(*f);
      if (!st) continue;
      const auto s = sensor.Measure(st->b_B);
      serial_frame::Measurement m;
      m.seq = st->seq;
      for (int i = 0; i < 3; ++i) m.counts[i] = static_cast<int32_t>(std::lround(s.b_meas_B[i] / (lsb_nT * 1e-9)));
      m.status = static_cast<uint8_t>((s.valid ? 1 : 0) | (s.valid ? 0 : 2));
      const auto out = serial_frame::Encode(serial_frame::EncodeMeasurement(m));
      try {
        if (line) {
          line->WriteAll(out.data(), out.size());
        } else if (::write(1, out.data(), out.size()) != static_cast<ssize_t>(out.size())) {
          rc = 1;
          g_stop = 1;
        }
      } catch (const std::exception&) {
        g_stop = 1;
      }
      ++answered;
    }
  }
  if (line) std::fprintf(stderr, "satsim-fake-magnetometer: %llu frames answered\n", static_cast<unsigned long long>(answered));
  if (!pty_link.empty()) {
    std::error_code ec;
    std::filesystem::remove(pty_link, ec);
  }
  return rc;
}
