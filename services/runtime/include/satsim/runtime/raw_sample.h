// A topic's serialized payload carried verbatim (DDS-NOTES: raw recording): the CDR bytes with their
// encapsulation header. A recorder stores what was on the wire without deserializing and serializing
// again, and a replayer writes recorded bytes unchanged. No middleware here: the DDS bus gives a raw form
// the real type's name, maximum size and keyedness (dds_types.h), the in-process bus needs nothing.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "satsim/runtime/bus.h"

namespace satsim::runtime {

struct RawSample {
  std::vector<uint8_t> cdr;   // encapsulation header + payload
};

// The header fields of a satsim sample from its CDR bytes (little- or big-endian encapsulation).
SampleHeader RawHeader(const RawSample& s);
// The same read in place: source_node points into cdr (empty when the bytes are too short for a header).
struct RawHeaderView {
  int64_t sim_time_ns = 0;
  uint64_t step = 0;
  std::string_view source_node;
  uint16_t instance_id = 0;   // 0 when the bytes end before it
  uint16_t spacecraft_id = 0;   // the key (0 when the bytes are too short)
};
RawHeaderView ReadRawHeader(const uint8_t* cdr, size_t size);

// TypeOps for the raw form of the generated type `type_name` (used by satsim-record and satsim-replay).
TypeOps MakeRawOps(const char* type_name);
const TypeOps& RawSelf();   // raw_ops of a raw form: it has no raw form of its own (throws)

}  // namespace satsim::runtime
