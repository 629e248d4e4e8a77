// libFuzzer target: on-board telecommand validation and the time-tagged queue (fsw/telecommands.h). The
// input is a stream of frames (fixed fields, then up to 16 args); every frame gets a verdict, a refused one
// changes nothing, and the queue's invariants hold.
#include <cstdlib>
#include <cstring>

#include "satsim/fsw/telecommands.h"

using namespace satsim::fsw;

namespace {
template <class T>
bool Take(const uint8_t*& p, const uint8_t* end, T* out) {
  if (static_cast<size_t>(end - p) < sizeof(T)) return false;
  std::memcpy(out, p, sizeof(T));
  p += sizeof(T);
  return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  TelecommandQueue q;
  const uint8_t* p = data;
  const uint8_t* end = data + size;
  int64_t now = 0;
  while (true) {
    TcFrame f;
    uint8_t nargs = 0, valid_crc = 0;
    if (!Take(p, end, &f.sequence_number) || !Take(p, end, &f.command) || !Take(p, end, &f.exec_time_ns) ||
        !Take(p, end, &nargs) || !Take(p, end, &valid_crc)) {
      break;
    }
    for (int i = 0; i < nargs % 17; ++i) {
      double a = 0;
      if (!Take(p, end, &a)) break;
      f.args.push_back(a);
    }
    f.crc32 = valid_crc & 1 ? TelecommandCrc32(f) : 0;
    const size_t pending = q.pending();
    const uint32_t last = q.last_sequence();
    const TcVerdict v = q.Submit(f, now);
    if (v.accepted == !v.reason.empty()) std::abort();
    if (!v.accepted && (q.pending() != pending || q.last_sequence() != last)) std::abort();   // refused: no change
    if (v.accepted && q.last_sequence() != f.sequence_number) std::abort();
    now += 1000000000LL * (valid_crc >> 1);
    int64_t previous = INT64_MIN;
    for (const auto& due : q.TakeDue(now)) {
      if (due.exec_time_ns > now || due.exec_time_ns < previous) std::abort();   // in order, only when due
      previous = due.exec_time_ns;
    }
  }
  return 0;
}
