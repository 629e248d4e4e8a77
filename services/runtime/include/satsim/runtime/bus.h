// The message bus behind a node's ports: in-process (InProcessBus) or DDS (DdsBus).
// Nodes never see which one they are on. Samples are plain value types generated from idl/satsim.idl.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

namespace eprosima::fastdds::dds { class TopicDataType; }

namespace satsim::runtime {

// Operations on one message type, without templates at the bus interface.
struct SampleHeader {
  int64_t sim_time_ns = 0;
  uint64_t step = 0;
  std::string source_node;
};

struct TypeOps {
  const char* type_name;
  eprosima::fastdds::dds::TopicDataType* (*make_dds_type)();
  void* (*create)();
  void (*destroy)(void*);
  SampleHeader (*header)(const void*);   // every type carries MsgHeader
  const TypeOps& (*raw_ops)();           // the verbatim-payload form of this type (raw_type.h)
  bool raw;                              // this is a raw form: samples are RawSample
  // Sets the key and header (spacecraft id, sim time, step, source node); nullptr for raw forms.
  void (*stamp)(void*, uint16_t spacecraft_id, const SampleHeader&) = nullptr;
};

// QoS by kind (docs/runtime.md):
//   kClock:   step protocol     RELIABLE, KEEP_ALL, VOLATILE
//   kCommand: commands, TCs     RELIABLE, KEEP_ALL, VOLATILE
//   kData:    truth, measurements RELIABLE KEEP_ALL in lockstep; BEST_EFFORT KEEP_LAST in paced mode
//   kState:   configuration, the last plan: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1
enum class QosKind { kClock, kCommand, kData, kState };
// The kinds' names as recordings store them (docs/recording.md): clock, command, data, state.
inline const char* QosKindName(QosKind q) {
  switch (q) {
    case QosKind::kClock: return "clock";
    case QosKind::kCommand: return "command";
    case QosKind::kData: return "data";
    default: return "state";
  }
}
inline QosKind QosKindFromName(const std::string& s) {
  if (s == "clock") return QosKind::kClock;
  if (s == "command") return QosKind::kCommand;
  if (s == "state") return QosKind::kState;
  return QosKind::kData;
}

class SampleSink {
 public:
  virtual ~SampleSink() = default;
  // Called with the bus mutex NOT held; the sink copies what it needs.
  virtual void OnSample(const void* sample) = 0;
};

class BusWriter {
 public:
  virtual ~BusWriter() = default;
  virtual void Write(const void* sample) = 0;
  // Number of matched readers (DDS) or subscribers (in-process).
  virtual int matched() const = 0;
  // Blocks until every matched reader has acknowledged every sample, or the timeout passes.
  virtual bool Flush(double timeout_s) { return true; }
};

class BusReader {
 public:
  virtual ~BusReader() = default;
  virtual int matched() const = 0;
  // Samples that never arrived (gaps in the writers' sequence numbers): always 0 for a reliable reader.
  virtual uint64_t lost() const { return 0; }
};

class Bus {
 public:
  virtual ~Bus() = default;
  virtual std::unique_ptr<BusWriter> CreateWriter(const std::string& topic, const TypeOps& type, QosKind qos) = 0;
  virtual std::unique_ptr<BusReader> CreateReader(const std::string& topic, const TypeOps& type, QosKind qos,
                                                  SampleSink* sink) = 0;
  virtual bool distributed() const = 0;
  // Whether a recording tap copies what this bus's writers write (DdsOptions::tap_process): the recorder
  // then reads the tap, not the writers' topics.
  virtual bool tapped() const { return false; }

  // Every sample delivery notifies this; hosts wait on it.
  std::mutex& mutex() { return mutex_; }
  std::condition_variable& cv() { return cv_; }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
};

}  // namespace satsim::runtime
