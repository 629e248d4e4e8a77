// Recordings are untrusted files (issue 17, docs/reliability.md): each crafted file the issue lists is
// refused with a message naming the table or field, quickly and in bounded memory, where before it made
// `satsim info` and `satsim-export` crash (SIGSEGV), print "stoi", hang or take gigabytes.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <string>

#include "idl_schema.h"
#include "recording.h"

using namespace satsim::recorder;

namespace {

std::string TempFile(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string dir = ::testing::TempDir() + "/satsim-crafted-" + info->name() + "-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

// A good recording, closed.
std::string Good(const std::string& name) {
  const std::string path = TempFile(name);
  RecordingWriter w(path);
  w.SetMeta("idl", "module m { struct S { long x; }; };");
  const int64_t id = w.AddTopic({0, "satsim/t", "m::S", "", "data"});
  const uint8_t payload[8] = {0, 1, 0, 0, 7, 0, 0, 0};
  w.Add(id, 0, 0, "n", 0, payload, sizeof payload);
  w.Close();
  return path;
}

void Sql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  EXPECT_EQ(rc, SQLITE_OK) << (err ? err : "") << " in " << sql;
  sqlite3_free(err);
  sqlite3_close(db);
}

std::string OpenError(const std::string& path) {
  try {
    RecordingReader r(path);
    for (const auto& t : r.Topics()) r.ForEach(t.id, INT64_MIN, INT64_MAX, [](const MessageRow&) {});
    return "";
  } catch (const RecordingError& e) {
    return e.what();
  }
}

}  // namespace

TEST(CraftedRecording, AGoodRecordingOpens) { EXPECT_EQ(OpenError(Good("good.db")), ""); }

TEST(CraftedRecording, NullTopicNameOrSourceNodeIsRefusedByTheSchemaCheck) {
  const std::string a = Good("null_topic.db");
  Sql(a, "DROP TABLE topics; CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type_name TEXT NOT NULL, "
         "type_description TEXT NOT NULL, qos TEXT NOT NULL); INSERT INTO topics VALUES(1, NULL, 'm::S', '', 'data');");
  EXPECT_NE(OpenError(a).find("table topics column 1 is 'name TEXT', expected 'name TEXT NOT NULL'"), std::string::npos)
      << OpenError(a);
  const std::string b = Good("null_source.db");
  Sql(b, "ALTER TABLE messages RENAME TO old; CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
         "sim_time_ns INTEGER NOT NULL, step INTEGER NOT NULL, source_node TEXT, recv_wall_ns INTEGER NOT NULL, "
         "payload BLOB NOT NULL); INSERT INTO messages SELECT id, topic_id, sim_time_ns, step, NULL, recv_wall_ns, "
         "payload FROM old; DROP TABLE old;");
  EXPECT_NE(OpenError(b).find("table messages column 4"), std::string::npos) << OpenError(b);
}

TEST(CraftedRecording, AFormatVersionThatIsNotANumberIsNamed) {
  const std::string p = Good("version.db");
  Sql(p, "UPDATE meta SET value = 'abc' WHERE key = 'format_version'");
  EXPECT_NE(OpenError(p).find("table meta: format_version 'abc'"), std::string::npos) << OpenError(p);
  Sql(p, "UPDATE meta SET value = '99999999999999999999' WHERE key = 'format_version'");
  EXPECT_NE(OpenError(p).find("format_version '99999999999999999999'"), std::string::npos) << OpenError(p);
}

TEST(CraftedRecording, AViewNamedMessagesIsNotATable) {
  const std::string p = Good("view.db");
  // A recursive CTE that would never end: refused before any query touches it.
  Sql(p, "DROP TABLE messages; CREATE VIEW messages AS WITH RECURSIVE r(id, topic_id, sim_time_ns, step, source_node, "
         "recv_wall_ns, payload) AS (SELECT 1, 1, 0, 0, 'n', 0, x'00' UNION ALL SELECT id + 1, 1, 0, 0, 'n', 0, x'00' "
         "FROM r) SELECT * FROM r;");
  const auto start = std::chrono::steady_clock::now();
  EXPECT_NE(OpenError(p).find("'messages' is a view, not a table"), std::string::npos) << OpenError(p);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}

TEST(CraftedRecording, DeeplyNestedIdlIsRefusedWithoutExhaustingTheStack) {
  std::string idl = "module m { struct S { ";
  for (int i = 0; i < 200000; ++i) idl += "sequence<";
  idl += "long";
  for (int i = 0; i < 200000; ++i) idl += ">";
  idl += " x; }; };";
  try {
    IdlSchema::Parse(idl);
    ADD_FAILURE() << "parsed";
  } catch (const IdlError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 16 levels of nesting"), std::string::npos) << e.what();
  }
  // A number that does not fit: named, not "stoi".
  try {
    IdlSchema::Parse("module m { struct S { long x[99999999999]; }; };");
    ADD_FAILURE() << "parsed";
  } catch (const IdlError& e) {
    EXPECT_NE(std::string(e.what()).find("a number of at most 9 digits"), std::string::npos) << e.what();
  }
}

TEST(CraftedRecording, AHugeSequenceStopsAtTheDecodeBudget) {
  const IdlSchema s = IdlSchema::Parse("module m { struct Big { sequence<octet> data; }; struct E { }; struct A { E e[999999999]; }; };");
  // 16 MB of octets: 16 million values would take gigabytes as text.
  std::vector<uint8_t> payload(4 + 4 + (16u << 20), 0);
  payload[1] = 1;
  const uint32_t n = 16u << 20;
  std::memcpy(payload.data() + 4, &n, 4);
  const auto start = std::chrono::steady_clock::now();
  try {
    s.Decode("m::Big", payload.data(), payload.size());
    ADD_FAILURE() << "decoded";
  } catch (const IdlError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 1000000 values in one sample"), std::string::npos) << e.what();
  }
  // An array of a billion empty structs reads no byte at all: the budget ends it too.
  const uint8_t tiny[4] = {0, 1, 0, 0};
  EXPECT_THROW(s.Decode("m::A", tiny, sizeof tiny), IdlError);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}
