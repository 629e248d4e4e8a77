// A DDS type support that carries a topic's serialized payload verbatim (DDS-NOTES: raw recording).
// It takes the real type's name, maximum size and keyedness, so that it matches the real writers; its
// samples are the CDR bytes (with the encapsulation header), so a recorder stores what was on the wire
// without deserializing and serializing again, and a replayer writes recorded bytes unchanged.
#pragma once

#include <fastdds/dds/topic/TopicDataType.hpp>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "satsim/runtime/bus.h"

namespace satsim::runtime {

struct RawSample {
  std::vector<uint8_t> cdr;   // encapsulation header + payload
};

class RawTopicType final : public eprosima::fastdds::dds::TopicDataType {
 public:
  // bounded: the real type's is_bounded() (Fast DDS sizes its payload pools from it). No satsim type is
  // served by data-sharing: they are keyed (docs/recording.md).
  RawTopicType(const std::string& type_name, uint32_t max_size, bool keyed, bool bounded = false);
  bool is_bounded() const override { return bounded_; }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  // Every satsim type's key is the leading `unsigned short spacecraft_id`.
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* ihandle, bool force_md5 = false) override;

 private:
  bool bounded_ = false;
};

// The header fields of a satsim sample from its CDR bytes (little- or big-endian encapsulation).
SampleHeader RawHeader(const RawSample& s);
// The same read in place: source_node points into cdr (empty when the bytes are too short for a header).
struct RawHeaderView {
  int64_t sim_time_ns = 0;
  uint64_t step = 0;
  std::string_view source_node;
};
RawHeaderView ReadRawHeader(const uint8_t* cdr, size_t size);

// TypeOps for the raw form of a generated type (used by satsim-record and satsim-replay).
const TypeOps& RawSelf();   // raw_ops of a raw form: itself is not needed, this placeholder is never called

template <class PubSub>
TypeOps MakeRawOps(const char* type_name) {
  return TypeOps{type_name,
                 // the name, maximum size and keyedness of the real type
                 []() -> eprosima::fastdds::dds::TopicDataType* {
                   PubSub r;
                   return new RawTopicType(r.getName(), r.m_typeSize, r.m_isGetKeyDefined, r.is_bounded());
                 },
                 []() -> void* { return new RawSample(); }, [](void* p) { delete static_cast<RawSample*>(p); },
                 [](const void* p) { return RawHeader(*static_cast<const RawSample*>(p)); }, &RawSelf, true};
}

}  // namespace satsim::runtime
