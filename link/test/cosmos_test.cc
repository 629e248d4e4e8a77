// The OpenC3 COSMOS plugin: groundstation/cosmos is exactly what link/pus.h's tables generate, and a reader
// of COSMOS's command and telemetry definition format (written here from COSMOS's documentation: bit
// offsets, negative offsets and sizes counted from the packet's end, ID items) builds from cmd.txt the very
// octets the link's encoder builds, and decodes with tlm.txt every kind of TM the link emits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "satsim/link/cosmos.h"
#include "satsim/link/pus.h"
#include "sample_tm.h"
#include "satsim/link/telecommand_dictionary.h"

namespace satsim::link {
namespace {

struct Item {
  std::string name, type;
  int offset = 0, size = 0;
  bool id = false;
  std::string id_value, default_value;
};
struct Packet {
  std::string name;
  std::vector<Item> items;
};

std::vector<std::string> Tokens(const std::string& line) {
  std::vector<std::string> t;
  size_t i = 0;
  while (i < line.size()) {
    if (std::isspace(static_cast<unsigned char>(line[i]))) {
      ++i;
    } else if (line[i] == '"') {
      const size_t j = line.find('"', i + 1);
      t.push_back(line.substr(i + 1, j - i - 1));
      i = j + 1;
    } else {
      size_t j = i;
      while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
      t.push_back(line.substr(i, j - i));
      i = j;
    }
  }
  return t;
}

// COMMAND/TELEMETRY blocks with their PARAMETER/ITEM lines (ID_ variants identify); other keywords skipped.
std::map<std::string, Packet> Parse(const std::string& text, bool commands) {
  std::map<std::string, Packet> out;
  std::istringstream in(text);
  std::string line;
  Packet* cur = nullptr;
  while (std::getline(in, line)) {
    const auto t = Tokens(line);
    if (t.empty() || t[0][0] == '#') continue;
    if (t[0] == (commands ? "COMMAND" : "TELEMETRY")) {
      EXPECT_EQ(t[1], "SATSIM");
      EXPECT_EQ(t[3], "BIG_ENDIAN");
      EXPECT_FALSE(out.count(t[2])) << t[2] << " defined twice";
      cur = &out[t[2]];
      cur->name = t[2];
      continue;
    }
    const std::string k = commands ? "PARAMETER" : "ITEM";
    if (t[0] != k && t[0] != "ID_" + k) continue;
    EXPECT_NE(cur, nullptr) << line;
    Item it;
    it.name = t[1];
    it.offset = std::stoi(t[2]);
    it.size = std::stoi(t[3]);
    it.type = t[4];
    it.id = t[0] != k;
    if (commands && it.type != "BLOCK" && it.type != "STRING") {
      it.default_value = t[7];
      if (it.id) {
        EXPECT_EQ(t[5], t[6]) << line;
      }
    }
    if (!commands && it.id) it.id_value = t[5];
    if (it.id && commands) it.id_value = t[7];
    cur->items.push_back(it);
  }
  return out;
}

// The absolute bit range of an item in a packet of `bits` bits.
std::pair<int, int> Range(const Item& it, int bits) {
  const int start = it.offset < 0 ? bits + it.offset : it.offset;
  const int size = it.size <= 0 ? bits - start + it.size : it.size;
  return {start, size};
}

uint64_t Bits(const std::vector<uint8_t>& p, int start, int size) {
  uint64_t v = 0;
  for (int b = start; b < start + size; ++b) v = (v << 1) | ((p[b / 8] >> (7 - b % 8)) & 1);
  return v;
}
void SetBits(std::vector<uint8_t>& p, int start, int size, uint64_t v) {
  for (int b = start + size - 1; b >= start; --b, v >>= 1) {
    p[b / 8] = static_cast<uint8_t>((p[b / 8] & ~(1 << (7 - b % 8))) | ((v & 1) << (7 - b % 8)));
  }
}

double Number(const Item& it, const std::vector<uint8_t>& p) {
  const auto [start, size] = Range(it, static_cast<int>(p.size() * 8));
  const uint64_t raw = Bits(p, start, size);
  if (it.type == "FLOAT") {
    double d;
    std::memcpy(&d, &raw, sizeof d);
    return d;
  }
  if (it.type == "INT") return static_cast<double>(static_cast<int64_t>(raw << (64 - size)) >> (64 - size));
  return static_cast<double>(raw);
}

// The one telemetry packet whose ID items all match.
const Packet& Identify(const std::map<std::string, Packet>& tlm, const std::vector<uint8_t>& p) {
  const Packet* found = nullptr;
  for (const auto& [name, pk] : tlm) {
    bool all = true;
    for (const auto& it : pk.items) {
      if (it.id && Number(it, p) != std::stod(it.id_value)) all = false;
    }
    if (all) {
      EXPECT_EQ(found, nullptr) << "two packets match: " << found->name << " and " << name;
      found = &pk;
    }
  }
  if (!found) throw std::runtime_error("no telemetry packet matches");
  return *found;
}

std::map<std::string, double> DecodeNumbers(const Packet& pk, const std::vector<uint8_t>& p) {
  std::map<std::string, double> v;
  for (const auto& it : pk.items) {
    if (it.type != "STRING" && it.type != "BLOCK") v[it.name] = Number(it, p);
  }
  return v;
}
std::string DecodeString(const Packet& pk, const std::string& name, const std::vector<uint8_t>& p) {
  for (const auto& it : pk.items) {
    if (it.name != name) continue;
    const auto [start, size] = Range(it, static_cast<int>(p.size() * 8));
    return std::string(p.begin() + start / 8, p.begin() + (start + size) / 8);
  }
  return "<none>";
}

// A command built from cmd.txt: every parameter its default unless given, the PEC as the CrcProtocol fills it.
std::vector<uint8_t> Build(const Packet& pk, const std::map<std::string, double>& values) {
  int bits = 0;
  for (const auto& it : pk.items) bits = std::max(bits, it.offset + std::max(it.size, 0));
  std::vector<uint8_t> p(bits / 8 + 2, 0);   // + the PEC at -16
  for (const auto& it : pk.items) {
    if (it.name == "PEC") continue;
    const auto [start, size] = Range(it, static_cast<int>(p.size() * 8));
    auto v = values.count(it.name) ? values.at(it.name) : std::stod(it.default_value);
    uint64_t raw;
    if (it.type == "FLOAT") {
      std::memcpy(&raw, &v, sizeof raw);
    } else {
      raw = static_cast<uint64_t>(static_cast<int64_t>(v)) & (size == 64 ? ~0ull : ((1ull << size) - 1));
    }
    SetBits(p, start, size, raw);
  }
  const uint16_t crc = Crc16CcittFalse(p.data(), p.size() - 2);
  p[p.size() - 2] = static_cast<uint8_t>(crc >> 8);
  p[p.size() - 1] = static_cast<uint8_t>(crc);
  return p;
}

std::string HexOf(const std::vector<uint8_t>& p) { return HexOctets(p.data(), p.size()); }

// COSMOS's names are the tables' in capitals.
std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

const CosmosFile& FileOf(const std::vector<CosmosFile>& files, const std::string& path) {
  for (const auto& f : files) {
    if (f.path == path) return f;
  }
  throw std::runtime_error(path + " not generated");
}

TEST(Cosmos, TheCommittedPluginIsTheGeneratorsOutput) {
  for (const CosmosFile& f : CosmosPlugin()) {
    const std::string path = std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/groundstation/cosmos/" + f.path;
    std::ifstream in(path);
    ASSERT_TRUE(in) << path << " is missing: build/bin/satsim-ground mdb --cosmos groundstation/cosmos";
    std::stringstream s;
    s << in.rdbuf();
    EXPECT_TRUE(s.str() == f.text) << path << " differs from link/pus.h's tables: regenerate it with "
                                   << "build/bin/satsim-ground mdb --cosmos groundstation/cosmos";
  }
}

TEST(Cosmos, ThePluginSpeaksOnlyLoopbackWithTheLinksCrc) {
  const std::string plugin = FileOf(CosmosPlugin(), "plugin.txt").text;
  EXPECT_NE(plugin.find("udp_interface.rb <%= link_host %> <%= tc_port %> <%= tm_port %> nil nil 1 10.0 nil 127.0.0.1"), std::string::npos);
  EXPECT_NE(plugin.find("VARIABLE link_host 127.0.0.1"), std::string::npos);
  EXPECT_NE(plugin.find("VARIABLE tc_port 10025"), std::string::npos);
  EXPECT_NE(plugin.find("VARIABLE tm_port 10015"), std::string::npos);
  EXPECT_NE(plugin.find("PROTOCOL WRITE CrcProtocol PEC FALSE ERROR -16 16 BIG_ENDIAN 0x1021 0xFFFF FALSE FALSE"), std::string::npos);
}

TEST(Cosmos, EveryCommandBuildsTheOctetsTheLinksEncoderBuilds) {
  const auto cmd = Parse(FileOf(CosmosPlugin(), "targets/SATSIM/cmd_tlm/cmd.txt").text, true);
  // The worked example of docs/ground-link.md: TC(17,1), APID 100, sequence 0, flags 0b1001.
  ASSERT_TRUE(cmd.count("TC_17_1"));
  EXPECT_EQ(HexOf(Build(cmd.at("TC_17_1"), {})), "18 64 c0 00 00 06 29 11 01 00 00 52 ff");
  size_t checked = 0;
  for (const auto& p : PusPackets()) {
    if (!p.telecommand) continue;
    const std::string n = "TC_" + std::to_string(p.service) + "_" + std::to_string(p.subtype);
    ASSERT_TRUE(cmd.count(n)) << n;
    TcPacket tc;
    tc.apid = 100;
    tc.sequence_count = 321;
    tc.ack_flags = kAckAll;
    tc.service = p.service;
    tc.subtype = p.subtype;
    tc.source_id = 7;
    std::map<std::string, double> values = {{"CCSDS_SEQCOUNT", 321}, {"PUS_ACK_FLAGS", kAckAll}, {"PUS_SOURCE_ID", 7}};
    if (p.command >= 0) {   // each argument its range's upper end (the default is tested by the link's own check below)
      TcFrame f;
      f.command = p.command;
      for (const auto& a : p.fields) {
        const double v = a.type == WireType::kInt8 ? -1 : a.max;
        f.args.push_back(v);
        values[Upper(a.name)] = v;
      }
      tc.app_data = EncodeCommandData(f);
    } else if (!p.layout.empty()) {
      continue;   // TC(11,4): a variable block (its N and activities are the ground system's to fill)
    }
    EXPECT_EQ(HexOf(Build(cmd.at(n), values)), HexOf(EncodeTc(tc))) << n;
    // Its defaults make a TC the link accepts.
    const auto def = Build(cmd.at(n), {});
    const TcCheck c = CheckTc(def.data(), def.size(), 100);
    EXPECT_TRUE(c.ok) << n << ": " << c.reason;
    if (p.command >= 0) {   // within every range; SET_ATTITUDE's unit quaternion is the operator's to give
      const CommandDecode k = DecodeCommandData(c.packet.subtype, c.packet.app_data);
      if (FindTelecommand(p.command)->rule) {
        EXPECT_NE(k.reason.find("norm"), std::string::npos) << n << ": " << k.reason;
      } else {
        EXPECT_EQ(k.code, FailureCode::kNone) << n << ": " << k.reason;
      }
    }
    ++checked;
  }
  EXPECT_GE(checked, 11u);
}

TmPacket Tm(uint8_t service, uint8_t subtype, std::vector<uint8_t> data) { return test::SampleTm(service, subtype, std::move(data)); }

TEST(Cosmos, EveryTmTheLinkEmitsDecodesWithTheTelemetryDefinitions) {
  const auto tlm = Parse(FileOf(CosmosPlugin(), "targets/SATSIM/cmd_tlm/tlm.txt").text, false);
  auto check_header = [](const std::map<std::string, double>& v, const std::vector<uint8_t>& raw) {
    EXPECT_EQ(v.at("CCSDS_APID"), 100);
    EXPECT_EQ(v.at("CCSDS_SEQCOUNT"), 1234);
    EXPECT_EQ(v.at("CCSDS_LENGTH"), raw.size() - 7);
    EXPECT_EQ(v.at("PUS_MSG_COUNTER"), 77);
    EXPECT_EQ(v.at("PUS_DESTINATION_ID"), 7);
    EXPECT_EQ(v.at("PUS_TIME_SECONDS") + v.at("PUS_TIME_FRACTION") / 65536.0, 2145916837.25);
    EXPECT_EQ(v.at("PEC"), Crc16CcittFalse(raw.data(), raw.size() - 2));
  };
  const uint32_t request = 0x1864C00D;
  auto raw = EncodeTm(Tm(1, 8, VerificationData(request, FailureCode::kArgumentRange, "args[1] (sign) = 3")));
  const Packet* pk = &Identify(tlm, raw);
  EXPECT_EQ(pk->name, "TM_1_8");
  auto v = DecodeNumbers(*pk, raw);
  check_header(v, raw);
  EXPECT_EQ(v["REQUEST_ID"], request);
  EXPECT_EQ(v["FAILURE_CODE"], 7);
  EXPECT_EQ(v["FAILURE_TEXT_LENGTH"], 18);
  EXPECT_EQ(DecodeString(*pk, "FAILURE_TEXT", raw), "args[1] (sign) = 3");
  for (const auto& e : EventDefinitions()) {
    raw = EncodeTm(Tm(5, e.subtype, EventData(e.id, request, FailureCode::kSequence, "why")));
    pk = &Identify(tlm, raw);
    EXPECT_EQ(pk->name, "TM_5_" + std::to_string(e.subtype));
    v = DecodeNumbers(*pk, raw);
    check_header(v, raw);
    EXPECT_EQ(v["EVENT_ID"], e.id);
    EXPECT_EQ(v["REQUEST_ID"], request);
    EXPECT_EQ(v["FAILURE_CODE"], 8);
    EXPECT_EQ(DecodeString(*pk, "TEXT", raw), "why");
  }
  for (const auto& h : HousekeepingStructures()) {
    OctetWriter w;
    w.U16(h.id);
    for (size_t i = 0; i < h.parameters.size(); ++i) w.F64(1000.5 + i);
    raw = EncodeTm(Tm(3, 25, w.bytes()));
    pk = &Identify(tlm, raw);
    EXPECT_EQ(pk->name, "HK_" + Upper(h.name));
    v = DecodeNumbers(*pk, raw);
    check_header(v, raw);
    for (size_t i = 0; i < h.parameters.size(); ++i) {
      EXPECT_EQ(v[Upper(h.parameters[i].name)], 1000.5 + i) << h.parameters[i].name;
    }
  }
  raw = EncodeTm(Tm(11, 10, EncodeActivities({{CucFromSeconds(5.5), {1, 2, 3, 4, 5, 6, 7}}})));
  pk = &Identify(tlm, raw);
  EXPECT_EQ(pk->name, "TM_11_10");
  v = DecodeNumbers(*pk, raw);
  EXPECT_EQ(v["N"], 1);
  EXPECT_EQ(DecodeString(*pk, "ACTIVITIES", raw).size(), 6u + 7u);
  for (uint8_t s : {1, 3, 7}) {
    raw = EncodeTm(Tm(1, s, VerificationData(request)));
    EXPECT_EQ(DecodeNumbers(Identify(tlm, raw), raw)["REQUEST_ID"], request);
  }
  raw = EncodeTm(Tm(17, 2, {}));
  EXPECT_EQ(Identify(tlm, raw).name, "TM_17_2");
  // Every TM definition of the table has its packet (TM(3,25): one per structure).
  for (const auto& p : PusPackets()) {
    if (p.telecommand || (p.service == 3 && p.subtype == 25)) continue;
    EXPECT_TRUE(tlm.count("TM_" + std::to_string(p.service) + "_" + std::to_string(p.subtype))) << p.name;
  }
  EXPECT_THROW(Identify(tlm, EncodeTm(Tm(99, 1, {}))), std::runtime_error);
}

}  // namespace
}  // namespace satsim::link
