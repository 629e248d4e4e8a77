#include "satsim/runtime/raw_type.h"

#include <cstring>
#include <map>
#include <stdexcept>

namespace satsim::runtime {

using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

RawTopicType::RawTopicType(const std::string& type_name, uint32_t max_size, bool keyed, bool bounded) : bounded_(bounded) {
  setName(type_name.c_str());
  m_typeSize = max_size;
  m_isGetKeyDefined = keyed;
  auto_fill_type_information(false);
  auto_fill_type_object(false);
}

bool RawTopicType::serialize(void* data, SerializedPayload_t* payload) {
  const auto& s = *static_cast<RawSample*>(data);
  if (s.cdr.size() > payload->max_size) return false;
  std::memcpy(payload->data, s.cdr.data(), s.cdr.size());
  payload->length = static_cast<uint32_t>(s.cdr.size());
  payload->encapsulation = s.cdr.size() >= 2 && s.cdr[1] == 0x01 ? CDR_LE : CDR_BE;
  return true;
}

bool RawTopicType::deserialize(SerializedPayload_t* payload, void* data) {
  auto& s = *static_cast<RawSample*>(data);
  s.cdr.assign(payload->data, payload->data + payload->length);
  return true;
}

std::function<uint32_t()> RawTopicType::getSerializedSizeProvider(void* data) {
  return [data]() { return static_cast<uint32_t>(static_cast<RawSample*>(data)->cdr.size()); };
}

void* RawTopicType::createData() { return new RawSample(); }
void RawTopicType::deleteData(void* data) { delete static_cast<RawSample*>(data); }

bool RawTopicType::getKey(void* data, InstanceHandle_t* handle, bool) {
  if (!m_isGetKeyDefined) return false;
  const auto& s = *static_cast<RawSample*>(data);
  if (s.cdr.size() < 6) return false;
  const bool le = s.cdr[1] == 0x01;
  const uint16_t id = le ? static_cast<uint16_t>(s.cdr[4] | (s.cdr[5] << 8)) : static_cast<uint16_t>((s.cdr[4] << 8) | s.cdr[5]);
  // The key hash of a key of at most 16 bytes: its big-endian CDR serialization, zero-padded.
  for (int i = 0; i < 16; ++i) handle->value[i] = 0;
  handle->value[0] = static_cast<uint8_t>(id >> 8);
  handle->value[1] = static_cast<uint8_t>(id & 0xff);
  return true;
}

const TypeOps& RawSelf() { throw std::logic_error("a raw type has no raw form of its own"); }

RawHeaderView ReadRawHeader(const uint8_t* cdr, size_t size) {
  RawHeaderView h;
  // CDR offsets after the 4-byte encapsulation: spacecraft_id @0, MsgHeader{sim_time_ns @8, step @16,
  // source_node: uint32 length @24, chars @28 (length counts the terminating NUL)}.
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
  h.sim_time_ns = static_cast<int64_t>(u(8, 8));
  h.step = u(16, 8);
  const uint32_t len = static_cast<uint32_t>(u(24, 4));
  if (len > 0 && 4 + 28 + static_cast<size_t>(len) <= size) {
    h.source_node = std::string_view(reinterpret_cast<const char*>(cdr + 4 + 28), len - 1);
  }
  return h;
}

SampleHeader RawHeader(const RawSample& s) {
  const RawHeaderView v = ReadRawHeader(s.cdr.data(), s.cdr.size());
  SampleHeader h;
  h.sim_time_ns = v.sim_time_ns;
  h.step = v.step;
  h.source_node = std::string(v.source_node);
  return h;
}

}  // namespace satsim::runtime

#include "satsim/runtime/message_traits.h"

namespace satsim::runtime {

const TypeOps* FindTypeOps(const std::string& type_name) {
  static const std::map<std::string, const TypeOps*> all = [] {
    std::map<std::string, const TypeOps*> m;
#define SATSIM_REGISTER_TYPE(T) m[std::string("satsim::msg::") + #T] = &MessageTraits<::satsim::msg::T>::Ops();
    SATSIM_ALL_MESSAGE_TYPES(SATSIM_REGISTER_TYPE)
#undef SATSIM_REGISTER_TYPE
    return m;
  }();
  auto it = all.find(type_name);
  return it == all.end() ? nullptr : it->second;
}

}  // namespace satsim::runtime
