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

}  // namespace satsim::runtime
