#include "satsim/runtime/dds_types.h"

#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "satsimPubSubTypes.h"
#include "satsim/runtime/message_traits.h"
#include "satsim/runtime/raw_type.h"

namespace satsim::runtime {

using eprosima::fastdds::dds::TopicDataType;

TopicDataType* MakeDdsType(const TypeOps& type) {
  static const std::map<std::string, std::function<TopicDataType*()>> all = [] {
    std::map<std::string, std::function<TopicDataType*()>> m;
#define SATSIM_DDS_TYPE(T) m[std::string("satsim::msg::") + #T] = [] { return new ::satsim::msg::T##PubSubType(); };
    SATSIM_ALL_MESSAGE_TYPES(SATSIM_DDS_TYPE)
    SATSIM_DDS_TYPE(TapBatch)
    SATSIM_DDS_TYPE(Frame)
#undef SATSIM_DDS_TYPE
    return m;
  }();
  auto it = all.find(type.type_name);
  if (it == all.end()) throw std::invalid_argument(std::string("no DDS type support for ") + type.type_name);
  if (!type.raw) return it->second();
  // A raw form takes the real type's name, maximum size and keyedness (raw_type.h).
  std::unique_ptr<TopicDataType> real(it->second());
  return new RawTopicType(real->getName(), real->m_typeSize, real->m_isGetKeyDefined, real->is_bounded());
}

}  // namespace satsim::runtime
