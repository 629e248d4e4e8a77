// The DDS type support of a raw form (raw_sample.h): it takes the real type's name, maximum size and
// keyedness, so that it matches the real writers; its samples are the CDR bytes. Part of the DDS adapter.
#pragma once

#include <fastdds/dds/topic/TopicDataType.hpp>

#include <cstdint>
#include <string>

#include "satsim/runtime/raw_sample.h"

namespace satsim::runtime {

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

}  // namespace satsim::runtime
