// satsim-fake-magnetometer: a stand-in for a real three-axis magnetometer on a serial line. It reads
// STIMULUS frames (the field applied to it) on stdin and answers each with a MEASUREMENT frame on stdout
// in its own units (counts of --lsb-nT), with its own noise and range. Protocol: devices/serial_frame.h.
// It knows nothing of DDS or of satsim's topics.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>

#include "satsim/devices/serial_frame.h"
#include "satsim/devices/magnetometer.h"

namespace serial_frame = satsim::devices::serial_frame;

int main(int argc, char** argv) {
  CLI::App app{"fake magnetometer hardware: framed serial protocol on stdin/stdout"};
  double noise_nT = 20, lsb_nT = 1, range_nT = 100000;
  uint64_t seed = 1;
  app.add_option("--noise-nT", noise_nT, "white noise per axis, 1 sigma [nT]");
  app.add_option("--lsb-nT", lsb_nT, "one count [nT]");
  app.add_option("--range-nT", range_nT, "full scale per axis [nT]");
  app.add_option("--seed", seed, "noise seed");
  CLI11_PARSE(app, argc, argv);
  satsim::devices::MagnetometerConfig c;
  c.noise_sigma = noise_nT * 1e-9;
  c.range = range_nT * 1e-9;
  c.seed = seed;
  satsim::devices::Magnetometer sensor(c);
  serial_frame::Decoder decoder;
  uint8_t buf[512];
  while (true) {
    const ssize_t n = ::read(0, buf, sizeof buf);
    if (n <= 0) return 0;   // the link closed: power off
    decoder.Feed(buf, static_cast<size_t>(n));
    while (auto f = decoder.Next()) {
      const auto st = serial_frame::DecodeStimulus(*f);
      if (!st) continue;
      const auto s = sensor.Measure(st->b_B);
      serial_frame::Measurement m;
      m.seq = st->seq;
      for (int i = 0; i < 3; ++i) m.counts[i] = static_cast<int32_t>(std::lround(s.b_meas_B[i] / (lsb_nT * 1e-9)));
      m.status = static_cast<uint8_t>((s.valid ? 1 : 0) | (s.valid ? 0 : 2));
      const auto out = serial_frame::Encode(serial_frame::EncodeMeasurement(m));
      if (::write(1, out.data(), out.size()) != static_cast<ssize_t>(out.size())) return 1;
    }
  }
}
