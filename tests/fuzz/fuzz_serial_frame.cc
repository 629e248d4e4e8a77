// libFuzzer target: the serial-line frame codec of the magnetometer bridge (devices/serial_frame.h) on an
// arbitrary byte stream, fed in pieces; every decoded frame is re-encoded and must decode to itself.
#include <cstdlib>

#include "satsim/devices/serial_frame.h"

namespace serial_frame = satsim::devices::serial_frame;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  serial_frame::Decoder d;
  size_t at = 0;
  while (at < size) {
    const size_t n = std::min<size_t>(size - at, 1 + data[at] % 37);   // pieces of varying size
    d.Feed(data + at, n);
    at += n;
    while (auto f = d.Next()) {
      if (auto s = serial_frame::DecodeStimulus(*f)) (void)serial_frame::EncodeStimulus(*s);
      if (auto m = serial_frame::DecodeMeasurement(*f)) (void)serial_frame::EncodeMeasurement(*m);
      const std::vector<uint8_t> bytes = serial_frame::Encode(*f);
      serial_frame::Decoder again;
      again.Feed(bytes.data(), bytes.size());
      auto g = again.Next();
      if (!g || g->type != f->type || g->payload != f->payload) std::abort();   // round trip broken
    }
  }
  return 0;
}
