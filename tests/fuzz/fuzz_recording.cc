// libFuzzer target: the recording reader (satsim info, satsim-export, satsim-replay) on arbitrary files.
// It must open a valid recording or refuse with a RecordingError, never crash or run away.
#include "fuzz_util.h"
#include "recording.h"

using satsim::recorder::MessageRow;
using satsim::recorder::RecordingError;
using satsim::recorder::RecordingReader;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 1 << 18) return 0;
  const std::string path = satsim::fuzz::AsFile(data, size, ".db");
  try {
    const RecordingReader r(path);
    (void)r.Meta("scenario");
    (void)r.indexed();
    int rows = 0;
    for (const auto& t : r.Topics()) {
      (void)r.Stats(t.id);
      r.ForEach(t.id, INT64_MIN, INT64_MAX, [&](const MessageRow&) { ++rows; });
    }
  } catch (const RecordingError&) {
  }
  return 0;
}
