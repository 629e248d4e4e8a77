// The IDL reader and CDR decoder behind satsim-export, checked against the generated types' own
// serialization (Fast CDR, as Fast DDS writes them on the wire).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "idl_schema.h"
#include "cdr_serialize.h"
#include "satsim/runtime/message_traits.h"
#include "satsim_idl_text.h"

using namespace satsim;
using recorder::FlatValue;
using recorder::IdlError;
using recorder::IdlSchema;

namespace {

template <class T>
std::vector<uint8_t> Serialize(T& sample) {
  return test::SerializeCdr(sample);
}

std::map<std::string, FlatValue> ByColumn(const std::vector<FlatValue>& v) {
  std::map<std::string, FlatValue> m;
  for (const auto& f : v) m[f.column] = f;
  return m;
}

const IdlSchema& Schema() {
  static const IdlSchema s = IdlSchema::Parse(kSatsimIdl);
  return s;
}

}  // namespace

TEST(IdlSchema, DecodesPlantTruthExactlyWithUnits) {
  msg::PlantTruth t;
  t.spacecraft_id(7);
  t.header().sim_time_ns(-123456789012345LL);
  t.header().step(42);
  t.header().source_node("plant");
  t.p_NB_N({7.0e6, -1.0 / 3.0, 1e-300});
  t.q_NB({0.5, -0.5, 0.5, std::nextafter(0.5, 1.0)});
  t.gimbal_angle({0.1, 0.2, 0.3});
  t.mass(123.25);
  const auto bytes = Serialize(t);
  const auto v = ByColumn(Schema().Decode("satsim::msg::PlantTruth", bytes.data(), bytes.size()));
  EXPECT_EQ(v.at("spacecraft_id").text, "7");
  EXPECT_EQ(v.at("header.sim_time_ns").text, "-123456789012345");
  EXPECT_EQ(v.at("header.sim_time_ns").unit, "ns");
  EXPECT_EQ(v.at("header.step").text, "42");
  EXPECT_EQ(v.at("header.source_node").text, "plant");
  EXPECT_EQ(std::stod(v.at("p_NB_N[1]").text), -1.0 / 3.0);   // %.17g round-trips
  EXPECT_EQ(std::stod(v.at("p_NB_N[2]").text), 1e-300);
  EXPECT_EQ(v.at("p_NB_N[0]").unit, "m");
  EXPECT_EQ(std::stod(v.at("q_NB[3]").text), std::nextafter(0.5, 1.0));
  EXPECT_EQ(v.at("q_NB[0]").unit, "");                          // "[-]" is dimensionless
  EXPECT_EQ(v.at("w_NB_B[0]").unit, "rad/s");
  EXPECT_EQ(std::stod(v.at("gimbal_angle[2]").text), 0.3);
  EXPECT_EQ(v.count("gimbal_angle[3]"), 0u);                    // a sequence has its length, not its bound
  EXPECT_EQ(v.at("mass").text, "123.25");
}

TEST(IdlSchema, DecodesStringsSequencesOfStructsAndEnums) {
  msg::StepBegin b;
  b.header().step(3);
  b.prev_time_ns(-1);
  b.state(msg::RUN_ABORTED);
  b.active_nodes({"plant", "", "magnetometer_x"});
  b.reason("a reason, with a comma");
  msg::TopicCount c1, c2;
  c1.topic("satsim/plant/truth");
  c1.count(18446744073709551615ULL);
  c2.topic("x");
  c2.count(1);
  b.clock_written({c1, c2});
  b.clock_next_time_ns(5);
  const auto bytes = Serialize(b);
  const auto v = ByColumn(Schema().Decode("StepBegin", bytes.data(), bytes.size()));
  EXPECT_EQ(v.at("prev_time_ns").text, "-1");
  EXPECT_EQ(v.at("state").text, "RUN_ABORTED");
  EXPECT_EQ(v.at("active_nodes[0]").text, "plant");
  EXPECT_EQ(v.at("active_nodes[1]").text, "");
  EXPECT_EQ(v.at("active_nodes[2]").text, "magnetometer_x");
  EXPECT_EQ(v.at("reason").text, "a reason, with a comma");
  EXPECT_EQ(v.at("clock_written[0].count").text, "18446744073709551615");
  EXPECT_EQ(v.at("clock_written[1].topic").text, "x");
  EXPECT_EQ(v.at("clock_next_time_ns").text, "5");
}

// Every topic type of the build decodes, consuming its whole payload (a wrong alignment or size rule
// would leave bytes over or run past the end).
template <class T>
void CheckWholePayload(const char* name, int* checked) {
  T s;
  s.spacecraft_id(1);
  s.header().source_node("n");
  const auto bytes = Serialize(s);
  EXPECT_NO_THROW(Schema().Decode(name, bytes.data(), bytes.size())) << name;
  EXPECT_THROW(Schema().Decode(name, bytes.data(), bytes.size() - 5), IdlError) << name << " truncated";
  ++*checked;
}

TEST(IdlSchema, EveryTopicTypeDecodesItsWholePayload) {
  int checked = 0;
#define SATSIM_CHECK_TYPE(T) CheckWholePayload<msg::T>(#T, &checked);
  SATSIM_ALL_MESSAGE_TYPES(SATSIM_CHECK_TYPE)
#undef SATSIM_CHECK_TYPE
  EXPECT_GE(checked, 20);
}

TEST(IdlSchema, MalformedInputGetsAClearError) {
  try {
    IdlSchema::Parse("module m {\n struct A {\n  double x\n };\n};\n");
    FAIL();
  } catch (const IdlError& e) {
    EXPECT_NE(std::string(e.what()).find("line 4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("';'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(IdlSchema::Parse("struct A { Missing m; };"), IdlError);
  const uint8_t junk[] = {0x42, 0x00, 0x00, 0x00, 1, 2, 3, 4};
  EXPECT_THROW(Schema().Decode("PlantTruth", junk, sizeof junk), IdlError);
  EXPECT_THROW(Schema().Decode("NoSuchType", junk, sizeof junk), IdlError);
  // Every byte after the encapsulation set to 0xFF: the first string length is then 4 G bytes, beyond
  // its bound: refused, not allocated.
  msg::StepBegin b;
  auto bytes = Serialize(b);
  for (size_t i = 4; i < bytes.size(); ++i) bytes[i] = 0xFF;
  EXPECT_THROW(Schema().Decode("StepBegin", bytes.data(), bytes.size()), IdlError);
}

TEST(IdlSchema, UnitsFromNameSuffixes) {
  EXPECT_EQ(IdlSchema::UnitFromName("hp_min_km"), "km");
  EXPECT_EQ(IdlSchema::UnitFromName("rate_degps"), "deg/s");
  EXPECT_EQ(IdlSchema::UnitFromName("angle_deg"), "deg");
  EXPECT_EQ(IdlSchema::UnitFromName("execute_time_ns"), "ns");
  EXPECT_EQ(IdlSchema::UnitFromName("mass"), "");
}

// The self-contained IDL of a type (what the console advertises as its "omgidl" schema) stands alone: parsed
// with nothing else it decodes the type's payloads to the very values the whole IDL gives, for every topic
// type; it names the type's modules and keeps its key.
template <class T>
void CheckSelfContained(const char* name, int* checked) {
  T s;
  s.spacecraft_id(7);
  s.header().source_node("node");
  s.header().sim_time_ns(123456789);
  const auto bytes = Serialize(s);
  const std::string text = Schema().SelfContainedIdl(name);
  IdlSchema alone;
  ASSERT_NO_THROW(alone = IdlSchema::Parse(text)) << name << ":\n" << text;
  const auto a = alone.Decode(name, bytes.data(), bytes.size()), b = Schema().Decode(name, bytes.data(), bytes.size());
  ASSERT_EQ(a.size(), b.size()) << name;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].column, b[i].column) << name;
    EXPECT_EQ(a[i].text, b[i].text) << name << " " << a[i].column;
  }
  EXPECT_EQ(alone.ScopedName(name), std::string("satsim::msg::") + name);
  EXPECT_NE(text.find("@key unsigned short spacecraft_id;"), std::string::npos) << text;
  ++*checked;
}

TEST(IdlSchema, SelfContainedIdlOfEveryTopicTypeStandsAlone) {
  int checked = 0;
#define SATSIM_CHECK_TYPE(T) CheckSelfContained<msg::T>(#T, &checked);
  SATSIM_ALL_MESSAGE_TYPES(SATSIM_CHECK_TYPE)
#undef SATSIM_CHECK_TYPE
  EXPECT_GE(checked, 20);
  // References come before their use, and a type that references nothing carries nothing else.
  const std::string truth = Schema().SelfContainedIdl("PlantTruth");
  EXPECT_LT(truth.find("struct MsgHeader"), truth.find("struct PlantTruth")) << truth;
  EXPECT_EQ(truth.find("TapBatch"), std::string::npos);
  // One module block for the one scope: "module satsim {" once.
  EXPECT_EQ(truth.find("module satsim {"), truth.rfind("module satsim {")) << truth;
  EXPECT_THROW(Schema().SelfContainedIdl("NoSuchType"), IdlError);
}
