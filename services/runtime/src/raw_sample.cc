#include "satsim/runtime/raw_sample.h"

#include <stdexcept>

namespace satsim::runtime {

const TypeOps& RawSelf() { throw std::logic_error("a raw type has no raw form of its own"); }

RawHeaderView ReadRawHeader(const uint8_t* cdr, size_t size) {
  RawHeaderView h;
  // CDR offsets after the 4-byte encapsulation: spacecraft_id @0, MsgHeader{sim_time_ns @8, step @16,
  // source_node: uint32 length @24, chars @28 (length counts the terminating NUL), instance_id: uint16 at
  // the next even offset}.
  if (size < 4 + 28) return h;
  const bool le = cdr[1] == 0x01;
  auto u = [&](size_t at, int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) {
      const uint64_t b = cdr[4 + at + (le ? i : n - 1 - i)];
      v |= b << (8 * i);
    }
    return v;
  };
  h.spacecraft_id = static_cast<uint16_t>(u(0, 2));
  h.sim_time_ns = static_cast<int64_t>(u(8, 8));
  h.step = u(16, 8);
  const uint32_t len = static_cast<uint32_t>(u(24, 4));
  if (len > 0 && 4 + 28 + static_cast<size_t>(len) <= size) {
    h.source_node = std::string_view(reinterpret_cast<const char*>(cdr + 4 + 28), len - 1);
    const size_t instance_at = (28 + static_cast<size_t>(len) + 1) & ~size_t{1};
    if (4 + instance_at + 2 <= size) h.instance_id = static_cast<uint16_t>(u(instance_at, 2));
  }
  return h;
}

SampleHeader RawHeader(const RawSample& s) {
  const RawHeaderView v = ReadRawHeader(s.cdr.data(), s.cdr.size());
  SampleHeader h;
  h.sim_time_ns = v.sim_time_ns;
  h.step = v.step;
  h.source_node = std::string(v.source_node);
  h.instance_id = v.instance_id;
  h.spacecraft_id = v.spacecraft_id;
  return h;
}

TypeOps MakeRawOps(const char* type_name) {
  TypeOps ops{};
  ops.type_name = type_name;
  ops.create = []() -> void* { return new RawSample(); };
  ops.destroy = [](void* p) { delete static_cast<RawSample*>(p); };
  ops.header = [](const void* p) { return RawHeader(*static_cast<const RawSample*>(p)); };
  ops.raw_ops = &RawSelf;
  ops.raw = true;
  ops.from_cdr = [](const uint8_t* cdr, size_t size, void* p) {
    static_cast<RawSample*>(p)->cdr.assign(cdr, cdr + size);
    return true;
  };
  return ops;
}

}  // namespace satsim::runtime
