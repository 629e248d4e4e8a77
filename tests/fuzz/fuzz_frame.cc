// libFuzzer target: the serial-line frame codec of the magnetometer bridge (devices/frame_codec.h) on an
// arbitrary byte stream, fed in pieces; every decoded frame is re-encoded and must decode to itself.
#include <cstdlib>

#include "satsim/devices/frame_codec.h"

namespace frames = satsim::devices::frames;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  frames::Decoder d;
  size_t at = 0;
  while (at < size) {
    const size_t n = std::min<size_t>(size - at, 1 + data[at] % 37);   // pieces of varying size
    d.Feed(data + at, n);
    at += n;
    while (auto f = d.Next()) {
      if (auto s = frames::DecodeStimulus(*f)) (void)frames::EncodeStimulus(*s);
      if (auto m = frames::DecodeMeasurement(*f)) (void)frames::EncodeMeasurement(*m);
      const std::vector<uint8_t> bytes = frames::Encode(*f);
      frames::Decoder again;
      again.Feed(bytes.data(), bytes.size());
      auto g = again.Next();
      if (!g || g->type != f->type || g->payload != f->payload) std::abort();   // round trip broken
    }
  }
  return 0;
}
