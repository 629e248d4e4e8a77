// The plan reader of `satsim-ground uplink`: a plan whose fields are not exactly what the on-board frame
// takes is refused whole, naming the telecommand's index and the field (issue 17); a good plan reads back
// the frames that were written.
#include <gtest/gtest.h>

#include <string>

#include "satsim/ground/plan_file.h"

using namespace satsim;

namespace {

const char* kGood = R"({"scenario_file": "s.yaml", "telecommands": [
  {"sequence_number": 7, "command": "THRUSTER_ON", "command_id": 4, "exec_time_ns": 1000000000000,
   "args": [120.5, -1], "crc32": 305419896},
  {"sequence_number": 4294967295, "command_id": 0, "exec_time_ns": 0, "args": [], "crc32": 0}]})";

// The good plan with telecommand 1's `field` set to `value` (JSON text).
std::string With(const std::string& field, const std::string& value) {
  std::string p = R"({"telecommands": [{"sequence_number": 1, "command_id": 0, "exec_time_ns": 5, "args": [], "crc32": 1},
    {"sequence_number": 2, "command_id": 0, "exec_time_ns": 5, "args": [], "crc32": 1}]})";
  const std::string key = "\"" + field + "\": ";
  const size_t second = p.find("{\"sequence_number\": 2");
  const size_t at = p.find(key, second);
  if (at == std::string::npos) throw std::logic_error("no field " + field);
  const size_t from = at + key.size();
  size_t to = from;
  int depth = 0;
  while (to < p.size() && (depth > 0 || (p[to] != ',' && p[to] != '}'))) {
    if (p[to] == '[' || p[to] == '{') ++depth;
    if (p[to] == ']' || p[to] == '}') --depth;
    ++to;
  }
  return p.substr(0, from) + value + p.substr(to);
}

void ExpectRefused(const std::string& text, const std::string& message) {
  try {
    ground::ReadPlan(text, "plan.json");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const ground::PlanError& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(PlanFile, AGoodPlanReadsBackExactly) {
  const ground::PlanFile p = ground::ReadPlan(kGood, "plan.json");
  EXPECT_EQ(p.scenario_file, "s.yaml");
  ASSERT_EQ(p.telecommands.size(), 2u);
  EXPECT_EQ(p.telecommands[0].sequence_number, 7u);
  EXPECT_EQ(p.telecommands[0].command, 4);
  EXPECT_EQ(p.telecommands[0].exec_time_ns, 1000000000000LL);
  ASSERT_EQ(p.telecommands[0].args.size(), 2u);
  EXPECT_EQ(p.telecommands[0].args[0], 120.5);
  EXPECT_EQ(p.telecommands[0].args[1], -1.0);
  EXPECT_EQ(p.telecommands[0].crc32, 305419896u);
  EXPECT_EQ(p.telecommands[1].sequence_number, 4294967295u);   // the reader's range; the FSW's window is on board
}

TEST(PlanFile, EveryMalformedFieldIsRefusedWithItsIndexAndName) {
  // The cases the issue lists: nothing is converted silently.
  ExpectRefused(With("sequence_number", "-1"),
                "plan.json: telecommands[1].sequence_number = -1: must be an integer in 1..4294967295");
  ExpectRefused(With("sequence_number", "1.9"), "telecommands[1].sequence_number = 1.9: must be an integer");
  ExpectRefused(With("sequence_number", "4294967296"), "telecommands[1].sequence_number = 4294967296");
  ExpectRefused(With("sequence_number", "0"), "telecommands[1].sequence_number = 0");
  ExpectRefused(With("sequence_number", "\"3\""), "telecommands[1].sequence_number = \"3\"");
  ExpectRefused(With("command_id", "1e10"), "telecommands[1].command_id = 10000000000.0: must be an integer in 0..6");
  ExpectRefused(With("command_id", "7"), "telecommands[1].command_id = 7: must be an integer in 0..6");
  ExpectRefused(With("exec_time_ns", "-5"), "telecommands[1].exec_time_ns = -5");
  ExpectRefused(With("exec_time_ns", "9223372036854775808"), "telecommands[1].exec_time_ns");
  ExpectRefused(With("crc32", "-1"), "telecommands[1].crc32 = -1");
  ExpectRefused(With("args", "{\"a\": 1.5}"), "telecommands[1].args = {\"a\":1.5}: must be a list of finite numbers");
  ExpectRefused(With("args", "[1, \"x\"]"), "telecommands[1].args[1] = \"x\": must be a finite number");
  ExpectRefused(With("args", "[1, null]"), "telecommands[1].args[1] = null");
  ExpectRefused(With("args", "[1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17]"), "telecommands[1].args has 17 values, at most 16");
  ExpectRefused(With("command_id", "0, \"command\": \"THRUSTER_ON\""), "telecommands[1].command = \"THRUSTER_ON\" does not match");
  ExpectRefused(R"({"telecommands": [5]})", "telecommands[0] = 5: must be an object");
  ExpectRefused(R"({"telecommands": [{"command_id": 0, "exec_time_ns": 5, "args": [], "crc32": 1}]})",
                "telecommands[0].sequence_number is missing");
  ExpectRefused(R"({"telecommands": {}})", "no telecommands array");
  ExpectRefused(R"([1, 2])", "a plan is a JSON object");
  ExpectRefused("{\"telecommands\": [", "not a plan (JSON)");
  ExpectRefused(R"({"scenario_file": 3, "telecommands": []})", "scenario_file must be a string");
}
