// The raw header reader (the recorder's and the tap's view of a sample without decoding it) against the
// generated types' own CDR serialization: every header field, for source names of odd and even length
// (the instance id sits after the name, at the next even offset), and a sample cut short.
#include <gtest/gtest.h>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include "satsim/runtime/message_traits.h"

using namespace satsim;
using namespace satsim::runtime;

namespace {

std::vector<uint8_t> Cdr(msg::MagnetometerMeasurement& m) {
  std::vector<char> buf(msg::MagnetometerMeasurement::getCdrSerializedSize(m) + 4);
  eprosima::fastcdr::FastBuffer fb(buf.data(), buf.size());
  eprosima::fastcdr::Cdr out(fb, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  out.serialize_encapsulation();
  m.serialize(out);
  return std::vector<uint8_t>(buf.begin(), buf.begin() + out.getSerializedDataLength());
}

}  // namespace

TEST(RawHeader, ReadsEveryHeaderFieldAsTheGeneratedCodeWroteIt) {
  const auto& ops = MessageTraits<msg::MagnetometerMeasurement>::Ops();
  for (const std::string name : {"magnetometer_b", "mag", "magnetometer", "m"}) {
    msg::MagnetometerMeasurement m;
    ops.stamp(&m, 3, SampleHeader{123456789012345, 4242, name, 7});
    const auto bytes = Cdr(m);
    const RawHeaderView h = ReadRawHeader(bytes.data(), bytes.size());
    EXPECT_EQ(h.sim_time_ns, 123456789012345);
    EXPECT_EQ(h.step, 4242u);
    EXPECT_EQ(h.source_node, name);
    EXPECT_EQ(h.instance_id, 7) << name;
    // And decoding the bytes gives the sample back.
    msg::MagnetometerMeasurement back;
    ASSERT_TRUE(ops.from_cdr(bytes.data(), bytes.size(), &back));
    EXPECT_EQ(ops.header(&back).instance_id, 7);
    EXPECT_EQ(back.spacecraft_id(), 3);
    // Cut short: no header fields beyond the bytes, and decoding refuses.
    EXPECT_EQ(ReadRawHeader(bytes.data(), 20).step, 0u);
    EXPECT_FALSE(ops.from_cdr(bytes.data(), 20, &back));
  }
}
