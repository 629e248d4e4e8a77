// The mission database: groundstation/mdb/satsim.xml is exactly what link/pus.h's tables generate (no hand
// copy drifts), it is well-formed XTCE for a ground system's decoder (xtce_decoder.h, tinyxml2, which shares
// no code with the link), and every kind of TM the link emits decodes with it to the link's own values.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "satsim/link/pus.h"
#include "sample_tm.h"
#include "satsim/link/xtce.h"
#include "xtce_decoder.h"

namespace satsim::link {
namespace {

TmPacket Tm(uint8_t service, uint8_t subtype, std::vector<uint8_t> data) { return test::SampleTm(service, subtype, std::move(data)); }

TEST(Xtce, TheCommittedMissionDatabaseIsTheGeneratorsOutput) {
  const std::string path = std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/groundstation/mdb/satsim.xml";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path << " is missing: build/bin/satsim-ground mdb --out " << path;
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_TRUE(s.str() == MissionDatabaseXtce()) << path << " differs from link/pus.h's tables: regenerate it with "
                                                << "build/bin/satsim-ground mdb --out groundstation/mdb/satsim.xml";
}

TEST(Xtce, EveryTmTheLinkEmitsDecodesWithTheMissionDatabaseAlone) {
  const test::XtceDecoder mdb(MissionDatabaseXtce());
  EXPECT_GE(mdb.containers(), 14u);
  // Verification, success and failure.
  const uint32_t request = 0x1864C00D;
  auto d = mdb.Decode(EncodeTm(Tm(1, 7, VerificationData(request))));
  EXPECT_EQ(d.container, "TM_1_7");
  EXPECT_EQ(d.numbers["ccsds_apid"], 100);
  EXPECT_EQ(d.numbers["ccsds_sequence_count"], 1234);
  EXPECT_EQ(d.numbers["pus_message_type_counter"], 77);
  EXPECT_EQ(d.numbers["pus_destination_id"], 7);
  EXPECT_EQ(d.numbers["pus_time"], 2145916837.25);
  EXPECT_EQ(d.numbers["TM_1_7_request_id"], request);
  d = mdb.Decode(EncodeTm(Tm(1, 2, VerificationData(request, FailureCode::kArgumentRange, "args[1] (sign) = 3"))));
  EXPECT_EQ(d.container, "TM_1_2");
  EXPECT_EQ(d.numbers["TM_1_2_failure_code"], 7);
  EXPECT_EQ(d.texts["TM_1_2_failure_text"], "args[1] (sign) = 3");
  // The test service, the schedule's report (its N), events.
  EXPECT_EQ(mdb.Decode(EncodeTm(Tm(17, 2, {}))).container, "TM_17_2");
  d = mdb.Decode(EncodeTm(Tm(11, 10, EncodeActivities({}))));
  EXPECT_EQ(d.container, "TM_11_10");
  EXPECT_EQ(d.numbers["TM_11_10_N"], 0);
  for (const auto& e : EventDefinitions()) {
    d = mdb.Decode(EncodeTm(Tm(5, e.subtype, EventData(e.id, request, FailureCode::kSequence, "why"))));
    const std::string c = "TM_5_" + std::to_string(e.subtype);
    EXPECT_EQ(d.container, c);
    EXPECT_EQ(d.numbers[c + "_event_id"], e.id);
    EXPECT_EQ(d.numbers[c + "_request_id"], request);
    EXPECT_EQ(d.numbers[c + "_failure_code"], 8);
    EXPECT_EQ(d.texts[c + "_text"], "why");
  }
  // Housekeeping: the structure's own container, every parameter in order.
  for (const auto& h : HousekeepingStructures()) {
    OctetWriter w;
    w.U16(h.id);
    for (size_t i = 0; i < h.parameters.size(); ++i) w.F64(1000.5 + i);
    d = mdb.Decode(EncodeTm(Tm(3, 25, w.bytes())));
    EXPECT_EQ(d.container, "TM_3_25_" + h.name);
    for (size_t i = 0; i < h.parameters.size(); ++i) EXPECT_EQ(d.numbers[h.name + "_" + h.parameters[i].name], 1000.5 + i);
  }
  // A TM of a service the database does not have matches no container; a TC is not TM.
  EXPECT_THROW(mdb.Decode(EncodeTm(Tm(99, 1, {}))), std::runtime_error);
  TcPacket tc;
  tc.apid = 100;
  tc.service = 17;
  tc.subtype = 1;
  EXPECT_THROW(mdb.Decode(EncodeTc(tc)), std::runtime_error);
  // Every TM definition of the table has its container.
  for (const auto& p : PusPackets()) {
    if (p.telecommand) continue;
    EXPECT_NE(MissionDatabaseXtce().find("<SequenceContainer name=\"TM_" + std::to_string(p.service) + "_" + std::to_string(p.subtype) + "\""),
              std::string::npos)
        << p.name;
  }
}

TEST(Xtce, EveryTelecommandHasAMetaCommandWithItsArguments) {
  const std::string x = MissionDatabaseXtce();
  tinyxml2::XMLDocument doc;
  ASSERT_EQ(doc.Parse(x.c_str(), x.size()), tinyxml2::XML_SUCCESS) << doc.ErrorStr();
  std::map<std::string, std::vector<std::string>> commands;
  for (const auto* m = doc.FirstChildElement("SpaceSystem")->FirstChildElement("CommandMetaData")->FirstChildElement("MetaCommandSet")
                           ->FirstChildElement("MetaCommand");
       m; m = m->NextSiblingElement("MetaCommand")) {
    auto& args = commands[m->Attribute("name")];
    if (const auto* list = m->FirstChildElement("ArgumentList")) {
      for (const auto* a = list->FirstChildElement("Argument"); a; a = a->NextSiblingElement("Argument")) args.push_back(a->Attribute("name"));
    }
  }
  for (const auto& p : PusPackets()) {
    if (!p.telecommand) continue;
    const std::string n = "TC_" + std::to_string(p.service) + "_" + std::to_string(p.subtype);
    ASSERT_TRUE(commands.count(n)) << n;
    std::vector<std::string> expected;
    for (const auto& f : p.fields) expected.push_back(f.name);
    EXPECT_EQ(commands[n], expected) << n;
  }
  EXPECT_TRUE(commands.count("pus_tc"));
}

}  // namespace
}  // namespace satsim::link
