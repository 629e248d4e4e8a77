// The message bus behind a node's ports: in-process (InProcessBus) or DDS (DdsBus).
// Nodes never see which one they are on. Samples are plain value types generated from idl/satsim.idl.
#pragma once

#include <array>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "satsim/runtime/fiber.h"

namespace satsim::runtime {

// Operations on one message type, without templates at the bus interface.
struct SampleHeader {
  int64_t sim_time_ns = 0;
  uint64_t step = 0;
  std::string source_node;
  uint16_t instance_id = 1;   // which unit of its kind the writing node is (NodeSpec's `instance`)
  uint16_t spacecraft_id = 0;  // the sample's key (read from a sample; stamp takes the id separately)
};

// No middleware type here: the DDS adapter finds a type's DDS type support from type_name and raw
// (dds_types.h), so nodes and the in-process bus build without Fast DDS (SATSIM_WITH_DDS=OFF).
struct TypeOps {
  const char* type_name;
  void* (*create)();
  void (*destroy)(void*);
  SampleHeader (*header)(const void*);   // every type carries MsgHeader
  const TypeOps& (*raw_ops)();           // the verbatim-payload form of this type (raw_sample.h)
  bool raw;                              // this is a raw form: samples are RawSample
  // Sets the key and header (spacecraft id, sim time, step, source node); nullptr for raw forms.
  void (*stamp)(void*, uint16_t spacecraft_id, const SampleHeader&) = nullptr;
  // Reads a sample from its CDR bytes (encapsulation header + payload, as on the wire and in a
  // recording); false if they do not decode (too short). A raw form copies the bytes.
  bool (*from_cdr)(const uint8_t* cdr, size_t size, void* sample) = nullptr;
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
// Whether a name is one of the QoS kinds' (topics.h's table is checked against it at compile time).
constexpr bool IsQosKindName(std::string_view s) { return s == "clock" || s == "command" || s == "state" || s == "data"; }
// The kind of a name (IsQosKindName); any other name is data.
inline QosKind QosKindFromName(const std::string& s) {
  if (s == "clock") return QosKind::kClock;
  if (s == "command") return QosKind::kCommand;
  if (s == "state") return QosKind::kState;
  return QosKind::kData;
}

// Who wrote a sample: the DDS writer's GUID (12 bytes of its participant's prefix, 4 of the entity);
// all zero on the in-process bus, where every writer belongs to the run.
struct WriterId {
  std::array<uint8_t, 16> guid{};
  bool known() const {
    for (uint8_t b : guid) {
      if (b) return true;
    }
    return false;
  }
};

// What a participant of the run says of itself (DDS: its USER_DATA, docs/reliability.md).
struct ParticipantClaim {
  std::string name;      // the participant's name (executable:process)
  bool satsim = false;   // its USER_DATA is satsim's
  std::string run_id;    // the run it belongs to
  std::string process;   // the scenario process it hosts ("" for tools: recorder, replay, uplink)
  std::string scenario;  // the scenario's name
  // DDS Security (docs/security.md): the subject of the certificate it authenticated with
  // ("CN=fsw,O=satsim"); "" on an unsecured domain.
  std::string identity;
};

class SampleSink {
 public:
  virtual ~SampleSink() = default;
  // Called with the bus mutex NOT held; the sink copies what it needs.
  virtual void OnSample(const void* sample) = 0;
  // The same, with the writer's identity (the DDS bus calls this): the step protocol's sinks check it.
  virtual void OnSampleFrom(const void* sample, const WriterId& /*writer*/) { OnSample(sample); }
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

// Whether a writer of spacecraft `writer` feeds a reader of spacecraft `reader` (0: shared, feeds and hears all;
// docs/scenario.md "Several spacecraft").
inline bool SpacecraftFeeds(uint16_t writer, uint16_t reader) { return writer == 0 || reader == 0 || writer == reader; }

class Bus {
 public:
  virtual ~Bus() = default;
  // `spacecraft`: a fleet's spacecraft endpoint (docs/scenario.md, "Several spacecraft"): it meets only that
  // spacecraft's and the shared (0) endpoints; 0: shared, it meets every endpoint of the topic.
  virtual std::unique_ptr<BusWriter> CreateWriter(const std::string& topic, const TypeOps& type, QosKind qos,
                                                  uint16_t spacecraft = 0) = 0;
  virtual std::unique_ptr<BusReader> CreateReader(const std::string& topic, const TypeOps& type, QosKind qos,
                                                  SampleSink* sink, uint16_t spacecraft = 0) = 0;
  virtual bool distributed() const = 0;
  // Whether a recording tap copies what this bus's writers write (DdsOptions::tap_process): the recorder
  // then reads the tap, not the writers' topics.
  virtual bool tapped() const { return false; }
  // What the writer's participant says of itself; false if the bus does not know it (in-process: every
  // writer is of the run, and the claim is left empty).
  virtual bool WriterClaim(const WriterId& /*writer*/, ParticipantClaim* /*claim*/) const { return false; }
  // A writer named for a log line or an error: its participant's name and GUID prefix.
  virtual std::string DescribeWriter(const WriterId& /*writer*/) const { return "an in-process writer"; }

  // Frames (docs/runtime.md "Frames"; DDS only, DdsOptions::frames): what this process writes between two of its
  // waits travels to the run's other processes as one sample per partition on satsim/frame/<process>, and their
  // readers hand each sample inside to the sinks of its topic as if it had come on that topic.
  virtual bool framed() const { return false; }
  // This process's frame in `spacecraft`'s partition (0: shared): the writer that the start-up counts the matched
  // readers of. Make it before the framed writers of that spacecraft.
  virtual std::unique_ptr<BusWriter> CreateFrameWriter(uint16_t spacecraft);
  // Reads the frames of `process` in `spacecraft`'s partition; a sample in them on a topic not in `topics` (what
  // that process's nodes write) is refused, counted in refused_frame_samples() and logged once.
  virtual std::unique_ptr<BusReader> CreateFrameReader(const std::string& process, uint16_t spacecraft,
                                                       const std::vector<std::string>& topics);
  // A writer whose samples go into this process's frame (and on the topic itself only when a reader outside the
  // run's processes has matched it: a console, satsim info); the sinks of the topic in this process get them at once.
  virtual std::unique_ptr<BusWriter> CreateFramedWriter(const std::string& topic, const TypeOps& type, QosKind qos,
                                                        uint16_t spacecraft = 0);
  // A sink fed with the topic's samples from the frames this process reads and from its own framed writers.
  virtual void AddFramedSink(const std::string& topic, const TypeOps& type, SampleSink* sink, uint16_t spacecraft = 0);
  // Sends what the framed writers wrote since the last call: one sample per partition that has any. A host calls it
  // before each wait (a process whose samples wait in its frame while it waits would stop the run). Not with the
  // bus mutex held.
  virtual void SendFrames() {}
  virtual uint64_t refused_frame_samples() const { return 0; }

  // Every sample delivery notifies this; hosts wait on it.
  std::mutex& mutex() { return mutex_; }
  std::condition_variable& cv() { return cv_; }
  // (DDS) A delivering thread has handed samples to their sinks and holds no lock: a host whose step loop runs on
  // a Fiber (docs/runtime.md "The host on the delivering thread") is carried on here, on this thread.
  void Delivered() {
    if (auto f = std::atomic_load(&waker_)) f->Poke();
  }
  void SetWaker(std::shared_ptr<Fiber> f) { std::atomic_store(&waker_, std::move(f)); }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::shared_ptr<Fiber> waker_;
};

// (A bus without frames has none of these: the host asks for them only when framed() says so.)
inline std::unique_ptr<BusWriter> Bus::CreateFrameWriter(uint16_t) { throw std::logic_error("this bus has no frames"); }
inline std::unique_ptr<BusReader> Bus::CreateFrameReader(const std::string&, uint16_t, const std::vector<std::string>&) {
  throw std::logic_error("this bus has no frames");
}
inline std::unique_ptr<BusWriter> Bus::CreateFramedWriter(const std::string&, const TypeOps&, QosKind, uint16_t) {
  throw std::logic_error("this bus has no frames");
}
inline void Bus::AddFramedSink(const std::string&, const TypeOps&, SampleSink*, uint16_t) {
  throw std::logic_error("this bus has no frames");
}

}  // namespace satsim::runtime
