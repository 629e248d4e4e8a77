// The DDS type support of a message type (the generated <T>PubSubType, or RawTopicType for a raw form),
// found from its TypeOps. The DDS adapter's half of message_traits.h: the node API never sees it.
#pragma once

#include "satsim/runtime/bus.h"

namespace eprosima::fastdds::dds { class TopicDataType; }

namespace satsim::runtime {

// A new type support for `type` (the caller owns it); throws std::invalid_argument for a type the
// generated code does not have.
eprosima::fastdds::dds::TopicDataType* MakeDdsType(const TypeOps& type);

}  // namespace satsim::runtime
