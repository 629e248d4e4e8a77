// The message types' CDR decoding (Fast CDR, the serialization library the generated types are written
// for; no DDS) and the registry of types by name.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include <map>

#include "satsim/runtime/message_traits.h"

namespace satsim::runtime {

template <class T>
bool FromCdr(const uint8_t* cdr, size_t size, void* sample) {
  try {
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(const_cast<uint8_t*>(cdr)), size);
    eprosima::fastcdr::Cdr in(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
    in.read_encapsulation();
    static_cast<T*>(sample)->deserialize(in);
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return false;   // too short, or a length beyond the buffer or the type's bound
  }
  return true;
}

#define SATSIM_INSTANTIATE(T) template bool FromCdr<::satsim::msg::T>(const uint8_t*, size_t, void*);
SATSIM_ALL_MESSAGE_TYPES(SATSIM_INSTANTIATE)
SATSIM_INSTANTIATE(TapBatch)
SATSIM_INSTANTIATE(Frame)
#undef SATSIM_INSTANTIATE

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
