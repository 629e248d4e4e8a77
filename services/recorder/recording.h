// The recording file of a run (docs/recording.md): one SQLite database, WAL mode.
//   meta(key, value)                                     format version, scenario, domain, start time
//   topics(id, name, type_name, type_description, qos)   type_description = the IDL of the type
//   messages(id, topic_id, sim_time_ns, step, source_node, recv_wall_ns, payload)
//                                                        payload = the sample's CDR serialization (with its
//                                                        4-byte encapsulation header), as on the wire
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace satsim::recorder {

inline constexpr int kFormatVersion = 1;

class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TopicRow {
  int64_t id = 0;
  std::string name, type_name, type_description, qos;
};

struct MessageRow {
  int64_t topic_id = 0;
  int64_t sim_time_ns = 0;
  uint64_t step = 0;
  std::string source_node;
  int64_t recv_wall_ns = 0;
  std::vector<uint8_t> payload;
};

class RecordingWriter {
 public:
  explicit RecordingWriter(const std::string& path);   // creates (replaces) the file
  ~RecordingWriter();
  void SetMeta(const std::string& key, const std::string& value);
  int64_t AddTopic(const TopicRow& t);
  void Add(const MessageRow& m);   // inside the open transaction
  // The same without a row to fill: the bytes are copied into the database before it returns.
  void Add(int64_t topic_id, int64_t sim_time_ns, uint64_t step, std::string_view source_node, int64_t recv_wall_ns,
           const uint8_t* payload, size_t payload_size);
  void Commit();                   // ends the transaction and opens the next
  // Commits and builds the index by topic and sim time (not kept up during the recording: it would cost
  // each insert a second B-tree update). A recording that was never closed (SIGKILL) lacks only the index:
  // the readers work without it, slower.
  void Close();
  // After a storage error (a full disk): drops the open transaction; what was committed stays readable.
  void Abandon();
  uint64_t messages() const { return messages_; }

 private:
  void Exec(const char* sql);
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  uint64_t messages_ = 0;
  bool closed_ = false;
  std::string path_;
};

// Read side: opens read-only and checks the file; RecordingError says what is wrong, never a crash.
class RecordingReader {
 public:
  explicit RecordingReader(const std::string& path);
  ~RecordingReader();
  std::string Meta(const std::string& key) const;
  std::vector<TopicRow> Topics() const;
  // Messages of a topic (or all when topic_id = 0) in sim-time order within [t0, t1] ns.
  void ForEach(int64_t topic_id, int64_t t0_ns, int64_t t1_ns, const std::function<void(const MessageRow&)>& f) const;
  struct TopicStats {
    uint64_t count = 0;
    int64_t first_ns = 0, last_ns = 0;
    uint64_t bytes = 0;
  };
  TopicStats Stats(int64_t topic_id) const;
  // Whether the index by topic and sim time is there (a recording that was never closed lacks it).
  bool indexed() const;
  // The nodes that wrote each topic (topic id -> source_node values).
  std::map<int64_t, std::set<std::string>> Sources() const;

 private:
  void Open();
  void CheckSchema() const;
  sqlite3* db_ = nullptr;
  std::string path_;
};

// The IDL text of one struct of idl/satsim.idl (compiled in), e.g. "struct PlantTruth { ... };".
std::string TypeDescription(const std::string& type_name);

}  // namespace satsim::recorder
