// Test helper: a sample serialized as Fast DDS puts it on the wire (Fast CDR, XCDR1 "DDS_CDR", with the
// 4-byte encapsulation header): the bytes a recording and the console hold.
#pragma once

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include <cstdint>
#include <vector>

namespace satsim::test {

template <class T>
std::vector<uint8_t> SerializeCdr(T& sample) {
  std::vector<char> buf(T::getCdrSerializedSize(sample) + 4);
  eprosima::fastcdr::FastBuffer fb(buf.data(), buf.size());
  eprosima::fastcdr::Cdr out(fb, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  out.serialize_encapsulation();
  sample.serialize(out);
  const auto* p = reinterpret_cast<const uint8_t*>(buf.data());
  return std::vector<uint8_t>(p, p + out.getSerializedDataLength());
}

}  // namespace satsim::test
