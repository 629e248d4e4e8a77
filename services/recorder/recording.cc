#include "recording.h"

#include <filesystem>

#include "satsim_idl_text.h"   // generated: kSatsimIdl, the text of idl/satsim.idl

namespace satsim::recorder {

namespace {
[[noreturn]] void Fail(sqlite3* db, const std::string& path, const std::string& what) {
  throw RecordingError(path + ": " + what + (db ? std::string(": ") + sqlite3_errmsg(db) : std::string()));
}
}  // namespace

RecordingWriter::RecordingWriter(const std::string& path) : path_(path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix, ec);
  if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) Fail(db_, path, "cannot create the recording");
  Exec("PRAGMA journal_mode=WAL");
  Exec("PRAGMA synchronous=NORMAL");
  Exec("CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT)");
  Exec("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT UNIQUE NOT NULL, type_name TEXT NOT NULL, "
       "type_description TEXT NOT NULL, qos TEXT NOT NULL)");
  Exec("CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL REFERENCES topics(id), "
       "sim_time_ns INTEGER NOT NULL, step INTEGER NOT NULL, source_node TEXT NOT NULL, recv_wall_ns INTEGER NOT NULL, "
       "payload BLOB NOT NULL)");
  SetMeta("format_version", std::to_string(kFormatVersion));
  if (sqlite3_prepare_v2(db_,
                         "INSERT INTO messages(topic_id, sim_time_ns, step, source_node, recv_wall_ns, payload) "
                         "VALUES(?, ?, ?, ?, ?, ?)",
                         -1, &insert_, nullptr) != SQLITE_OK) {
    Fail(db_, path, "cannot prepare the insert");
  }
  Exec("BEGIN");
}

RecordingWriter::~RecordingWriter() {
  if (!db_) return;
  try {
    Close();
  } catch (const std::exception&) {
    // (A destructor cannot report it: what was committed stays readable. Call Close to see the error.)
  }
  sqlite3_finalize(insert_);
  sqlite3_exec(db_, "PRAGMA wal_checkpoint(TRUNCATE)", nullptr, nullptr, nullptr);
  sqlite3_close(db_);
}

void RecordingWriter::Exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string e = err ? err : "?";
    sqlite3_free(err);
    throw RecordingError(path_ + ": " + sql + ": " + e);
  }
}

void RecordingWriter::SetMeta(const std::string& key, const std::string& value) {
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db_, "INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)", -1, &st, nullptr);
  sqlite3_bind_text(st, 1, key.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 2, value.c_str(), -1, SQLITE_TRANSIENT);
  const int rc = sqlite3_step(st);
  sqlite3_finalize(st);
  if (rc != SQLITE_DONE) Fail(db_, path_, "cannot write meta " + key);
}

int64_t RecordingWriter::AddTopic(const TopicRow& t) {
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db_, "INSERT INTO topics(name, type_name, type_description, qos) VALUES(?, ?, ?, ?)", -1, &st,
                     nullptr);
  sqlite3_bind_text(st, 1, t.name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 2, t.type_name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 3, t.type_description.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 4, t.qos.c_str(), -1, SQLITE_TRANSIENT);
  const int rc = sqlite3_step(st);
  sqlite3_finalize(st);
  if (rc != SQLITE_DONE) Fail(db_, path_, "cannot add topic " + t.name);
  return sqlite3_last_insert_rowid(db_);
}

void RecordingWriter::Add(const MessageRow& m) {
  Add(m.topic_id, m.sim_time_ns, m.step, m.source_node, m.recv_wall_ns, m.payload.data(), m.payload.size());
}

void RecordingWriter::Add(int64_t topic_id, int64_t sim_time_ns, uint64_t step, std::string_view source_node,
                          int64_t recv_wall_ns, const uint8_t* payload, size_t payload_size) {
  if (closed_) throw RecordingError(path_ + ": the recording is closed");
  // SQLITE_STATIC: the step below copies the bytes; nothing of the caller's is kept after the reset.
  sqlite3_bind_int64(insert_, 1, topic_id);
  sqlite3_bind_int64(insert_, 2, sim_time_ns);
  sqlite3_bind_int64(insert_, 3, static_cast<int64_t>(step));
  sqlite3_bind_text(insert_, 4, source_node.data(), static_cast<int>(source_node.size()), SQLITE_STATIC);
  sqlite3_bind_int64(insert_, 5, recv_wall_ns);
  sqlite3_bind_blob(insert_, 6, payload, static_cast<int>(payload_size), SQLITE_STATIC);
  const int rc = sqlite3_step(insert_);
  sqlite3_reset(insert_);
  if (rc != SQLITE_DONE) Fail(db_, path_, "cannot insert a message");
  ++messages_;
}

void RecordingWriter::Commit() {
  if (closed_) throw RecordingError(path_ + ": the recording is closed");
  Exec("COMMIT");
  Exec("BEGIN");
}

void RecordingWriter::Abandon() {
  if (closed_) return;
  closed_ = true;
  sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);   // (may fail too: the last commit stands)
}

void RecordingWriter::Close() {
  if (closed_) return;
  closed_ = true;
  Exec("COMMIT");
  Exec("CREATE INDEX IF NOT EXISTS messages_by_topic_time ON messages(topic_id, sim_time_ns)");
}

RecordingReader::RecordingReader(const std::string& path) : path_(path) {
  if (!std::filesystem::exists(path)) throw RecordingError(path + ": no such recording");
  try {
    Open();
  } catch (...) {
    // A refused file: the destructor does not run for a constructor that throws (found by fuzz_recording:
    // every refused recording leaked its SQLite connection).
    if (db_) sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

void RecordingReader::Open() {
  const std::string& path = path_;
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    Fail(db_, path, "cannot open the recording");
  }
  // Several processes open a recording at once (a replay node and the scenario checks of the others):
  // whoever comes second waits for the first one's brief lock instead of failing with "database is locked".
  sqlite3_busy_timeout(db_, 10000);
  // A file is untrusted (docs/reliability.md): no SQL functions from its schema (views, triggers) run with
  // this connection's rights, and it cannot be used to write.
  sqlite3_db_config(db_, SQLITE_DBCONFIG_TRUSTED_SCHEMA, 0, nullptr);
  sqlite3_db_config(db_, SQLITE_DBCONFIG_DEFENSIVE, 1, nullptr);
  CheckSchema();
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, "SELECT value FROM meta WHERE key = 'format_version'", -1, &st, nullptr) != SQLITE_OK) {
    Fail(db_, path, "not a satsim recording");
  }
  const int rc = sqlite3_step(st);
  const unsigned char* text = rc == SQLITE_ROW ? sqlite3_column_text(st, 0) : nullptr;
  const std::string v = text ? reinterpret_cast<const char*>(text) : "";
  sqlite3_finalize(st);
  if (v.empty()) Fail(nullptr, path, "not a satsim recording (table meta: no format_version)");
  if (v != std::to_string(kFormatVersion)) {
    throw RecordingError(path + ": table meta: format_version '" + v.substr(0, 40) + "' is not a format this build reads (" +
                         std::to_string(kFormatVersion) + ")");
  }
  if (sqlite3_prepare_v2(db_, "PRAGMA quick_check", -1, &st, nullptr) == SQLITE_OK) {
    const int qc = sqlite3_step(st);
    const std::string r = qc == SQLITE_ROW ? reinterpret_cast<const char*>(sqlite3_column_text(st, 0)) : "";
    sqlite3_finalize(st);
    if (r != "ok") throw RecordingError(path + ": the recording is damaged: " + (r.empty() ? sqlite3_errmsg(db_) : r));
  }
}

// The tables a recording must have, exactly as RecordingWriter makes them: tables (never views) with these
// columns, types and NOT NULL constraints (so that a NULL can never reach a reader).
void RecordingReader::CheckSchema() const {
  struct Column {
    const char* name;
    const char* type;
    bool not_null;
  };
  struct Table {
    const char* name;
    std::vector<Column> columns;
  };
  const std::vector<Table> expected = {
      {"meta", {{"key", "TEXT", false}, {"value", "TEXT", false}}},
      {"topics",
       {{"id", "INTEGER", false}, {"name", "TEXT", true}, {"type_name", "TEXT", true}, {"type_description", "TEXT", true},
        {"qos", "TEXT", true}}},
      {"messages",
       {{"id", "INTEGER", false}, {"topic_id", "INTEGER", true}, {"sim_time_ns", "INTEGER", true}, {"step", "INTEGER", true},
        {"source_node", "TEXT", true}, {"recv_wall_ns", "INTEGER", true}, {"payload", "BLOB", true}}},
  };
  for (const auto& t : expected) {
    sqlite3_stmt* st = nullptr;
    // (A truncated or foreign file: SQLite says "file is not a database" or "malformed" here.)
    if (sqlite3_prepare_v2(db_, "SELECT type FROM sqlite_schema WHERE name = ?", -1, &st, nullptr) != SQLITE_OK) {
      Fail(db_, path_, "not a satsim recording");
    }
    sqlite3_bind_text(st, 1, t.name, -1, SQLITE_STATIC);
    std::string type;
    if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_text(st, 0)) {
      type = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    }
    sqlite3_finalize(st);
    if (type.empty()) Fail(nullptr, path_, std::string("not a satsim recording (no table ") + t.name + ")");
    if (type != "table") Fail(nullptr, path_, std::string("'") + t.name + "' is a " + type + ", not a table");
    const std::string sql = std::string("PRAGMA table_info(") + t.name + ")";
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) Fail(db_, path_, "cannot read table " + std::string(t.name));
    size_t i = 0;
    std::string problem;
    while (sqlite3_step(st) == SQLITE_ROW) {
      const auto text = [&](int c) {
        const unsigned char* v = sqlite3_column_text(st, c);
        return std::string(v ? reinterpret_cast<const char*>(v) : "");
      };
      const std::string name = text(1), type_name = text(2);
      const bool not_null = sqlite3_column_int(st, 3) != 0;
      if (problem.empty()) {
        if (i >= t.columns.size()) {
          problem = "has an extra column " + name;
        } else if (name != t.columns[i].name || type_name != t.columns[i].type || (t.columns[i].not_null && !not_null)) {
          problem = "column " + std::to_string(i) + " is '" + name + " " + type_name + (not_null ? " NOT NULL" : "") +
                    "', expected '" + t.columns[i].name + " " + t.columns[i].type +
                    (t.columns[i].not_null ? " NOT NULL" : "") + "'";
        }
      }
      ++i;
    }
    sqlite3_finalize(st);
    if (problem.empty() && i != t.columns.size()) problem = "has " + std::to_string(i) + " columns, expected " + std::to_string(t.columns.size());
    if (!problem.empty()) Fail(nullptr, path_, std::string("table ") + t.name + " " + problem);
  }
}

RecordingReader::~RecordingReader() {
  if (db_) sqlite3_close(db_);
}

std::string RecordingReader::Meta(const std::string& key) const {
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db_, "SELECT value FROM meta WHERE key = ?", -1, &st, nullptr);
  sqlite3_bind_text(st, 1, key.c_str(), -1, SQLITE_TRANSIENT);
  std::string v;
  if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_text(st, 0)) v = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
  sqlite3_finalize(st);
  return v;
}

std::vector<TopicRow> RecordingReader::Topics() const {
  std::vector<TopicRow> out;
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, "SELECT id, name, type_name, type_description, qos FROM topics ORDER BY id", -1, &st,
                         nullptr) != SQLITE_OK) {
    Fail(db_, path_, "cannot read the topics");
  }
  while (sqlite3_step(st) == SQLITE_ROW) {
    TopicRow t;
    t.id = sqlite3_column_int64(st, 0);
    t.name = reinterpret_cast<const char*>(sqlite3_column_text(st, 1));
    t.type_name = reinterpret_cast<const char*>(sqlite3_column_text(st, 2));
    t.type_description = reinterpret_cast<const char*>(sqlite3_column_text(st, 3));
    t.qos = reinterpret_cast<const char*>(sqlite3_column_text(st, 4));
    out.push_back(t);
  }
  sqlite3_finalize(st);
  return out;
}

void RecordingReader::ForEach(int64_t topic_id, int64_t t0, int64_t t1,
                              const std::function<void(const MessageRow&)>& f) const {
  sqlite3_stmt* st = nullptr;
  const char* sql = topic_id > 0
                        ? "SELECT topic_id, sim_time_ns, step, source_node, recv_wall_ns, payload FROM messages "
                          "WHERE topic_id = ?1 AND sim_time_ns BETWEEN ?2 AND ?3 ORDER BY sim_time_ns, recv_wall_ns, id"
                        : "SELECT topic_id, sim_time_ns, step, source_node, recv_wall_ns, payload FROM messages "
                          "WHERE ?1 = 0 AND sim_time_ns BETWEEN ?2 AND ?3 ORDER BY sim_time_ns, recv_wall_ns, id";
  if (sqlite3_prepare_v2(db_, sql, -1, &st, nullptr) != SQLITE_OK) Fail(db_, path_, "cannot read the messages");
  sqlite3_bind_int64(st, 1, topic_id);
  sqlite3_bind_int64(st, 2, t0);
  sqlite3_bind_int64(st, 3, t1);
  MessageRow m;
  int rc;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
    m.topic_id = sqlite3_column_int64(st, 0);
    m.sim_time_ns = sqlite3_column_int64(st, 1);
    m.step = static_cast<uint64_t>(sqlite3_column_int64(st, 2));
    const unsigned char* source = sqlite3_column_text(st, 3);   // (NOT NULL by the checked schema; "" if empty)
    m.source_node = source ? reinterpret_cast<const char*>(source) : "";
    m.recv_wall_ns = sqlite3_column_int64(st, 4);
    const auto* b = static_cast<const uint8_t*>(sqlite3_column_blob(st, 5));
    const int n = sqlite3_column_bytes(st, 5);
    if (b) m.payload.assign(b, b + n);
    else m.payload.clear();
    f(m);
  }
  sqlite3_finalize(st);
  if (rc != SQLITE_DONE) Fail(db_, path_, "reading the messages failed");
}

RecordingReader::TopicStats RecordingReader::Stats(int64_t topic_id) const {
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db_,
                     "SELECT COUNT(*), COALESCE(MIN(sim_time_ns), 0), COALESCE(MAX(sim_time_ns), 0), "
                     "COALESCE(SUM(LENGTH(payload)), 0) FROM messages WHERE topic_id = ?",
                     -1, &st, nullptr);
  sqlite3_bind_int64(st, 1, topic_id);
  TopicStats s;
  if (sqlite3_step(st) == SQLITE_ROW) {
    s.count = static_cast<uint64_t>(sqlite3_column_int64(st, 0));
    s.first_ns = sqlite3_column_int64(st, 1);
    s.last_ns = sqlite3_column_int64(st, 2);
    s.bytes = static_cast<uint64_t>(sqlite3_column_int64(st, 3));
  }
  sqlite3_finalize(st);
  return s;
}

bool RecordingReader::indexed() const {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, "SELECT 1 FROM sqlite_master WHERE type = 'index' AND name = 'messages_by_topic_time'", -1,
                         &st, nullptr) != SQLITE_OK) {
    Fail(db_, path_, "cannot read the schema");
  }
  const bool found = sqlite3_step(st) == SQLITE_ROW;
  sqlite3_finalize(st);
  return found;
}

std::map<int64_t, std::set<std::string>> RecordingReader::Sources() const {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, "SELECT DISTINCT topic_id, source_node FROM messages", -1, &st, nullptr) != SQLITE_OK) {
    Fail(db_, path_, "cannot read the messages");
  }
  std::map<int64_t, std::set<std::string>> out;
  while (sqlite3_step(st) == SQLITE_ROW) {
    out[sqlite3_column_int64(st, 0)].insert(reinterpret_cast<const char*>(sqlite3_column_text(st, 1)));
  }
  sqlite3_finalize(st);
  return out;
}

std::string TypeDescription(const std::string& type_name) {
  const std::string idl = kSatsimIdl;
  std::string name = type_name;
  const auto colon = name.rfind(':');
  if (colon != std::string::npos) name = name.substr(colon + 1);
  const auto start = idl.find("struct " + name + " ");
  if (start == std::string::npos) return "";
  const auto end = idl.find("};", start);
  return idl.substr(start, end == std::string::npos ? std::string::npos : end + 2 - start);
}

}  // namespace satsim::recorder
