#include "satsim/runtime/dds_bus.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastrtps/config.h>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <spdlog/spdlog.h>
#include <netdb.h>
#include <arpa/inet.h>
#include <unistd.h>

#include <fcntl.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <atomic>
#include <cstdio>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "dds_frames.h"
#include "dds_tap.h"
#include "satsim/security/identity.h"
#include "satsim/runtime/dds_types.h"
#include "satsim/runtime/message_traits.h"
#include "satsim/runtime/topics.h"

#ifndef SATSIM_INSTALLED_PROFILE
#define SATSIM_INSTALLED_PROFILE ""
#endif
#ifndef SATSIM_SOURCE_PROFILE
#define SATSIM_SOURCE_PROFILE ""
#endif

namespace satsim::runtime {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

// The discovery server's GUID prefix for server id 0 (Fast DDS convention, see DDS-NOTES).
constexpr const char* kServerPrefix = "44.53.00.5f.45.50.52.4f.53.49.4d.41";

bool Readable(const std::string& p) { return !p.empty() && access(p.c_str(), R_OK) == 0; }

void LoadProfilesOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Never pick up a DEFAULT_FASTRTPS_PROFILES.xml from the working directory.
    setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
    const std::string path = DdsProfilePath();
    if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("cannot load the satsim DDS profile file " + path);
    }
  });
}

// SATSIM_DDS_DATA_SHARING=off: no data-sharing delivery (containers with their own ipc namespace).
bool DataSharingOff() {
  const char* v = std::getenv("SATSIM_DDS_DATA_SHARING");
  return v && std::string(v) == "off";
}

// An IPv4 address for a host name or dotted address (the discovery server's container name, say).
std::string ResolveIPv4(const std::string& host) {
  in_addr a{};
  if (inet_pton(AF_INET, host.c_str(), &a) == 1) return host;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  addrinfo* res = nullptr;
  for (int attempt = 0; attempt < 50; ++attempt) {   // a container's name may take a moment to appear
    if (getaddrinfo(host.c_str(), nullptr, &hints, &res) == 0 && res) break;
    res = nullptr;
    usleep(100000);
  }
  if (!res) throw std::runtime_error("cannot resolve the discovery server host '" + host + "'");
  char buf[INET_ADDRSTRLEN];
  inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr, buf, sizeof buf);
  freeaddrinfo(res);
  return buf;
}

// SATSIM_DISCOVERY_SERVER=host:port puts every participant on that discovery server (containers);
// SATSIM_RUN_ID names the run when the options do not.
DdsOptions WithEnvironment(DdsOptions o) {
  if (const char* v = std::getenv("SATSIM_DISCOVERY_SERVER")) {
    const std::string s = v;
    const auto colon = s.rfind(':');
    o.discovery = "server";
    o.server_host = colon == std::string::npos ? s : s.substr(0, colon);
    if (colon != std::string::npos) {
      const std::string port = s.substr(colon + 1);
      char* end = nullptr;
      errno = 0;
      const long p = std::strtol(port.c_str(), &end, 10);
      if (port.empty() || *end != '\0' || errno != 0 || p < 1 || p > 65535) {
        throw std::invalid_argument("SATSIM_DISCOVERY_SERVER = '" + s + "': the port must be an integer in 1..65535");
      }
      o.server_port = static_cast<int>(p);
    }
  }
  if (o.identity_dir.empty()) {
    const char* v = std::getenv("SATSIM_IDENTITY");
    o.identity_dir = v && *v ? v : o.default_identity_dir;
  }
  if (!o.run_id.empty()) {
    CheckRunId(o.run_id, "the run id");
  } else if (const char* v = std::getenv("SATSIM_RUN_ID"); v && *v) {
    o.run_id = v;
    CheckRunId(o.run_id, "SATSIM_RUN_ID");
  }
  return o;
}

// USER_DATA of a satsim participant: "satsim.run=<id>;process=<p>;scenario=<s>" (fields without ';').
std::string ClaimText(const DdsOptions& o) {
  auto clean = [](std::string v) {
    std::replace(v.begin(), v.end(), ';', '_');
    return v;
  };
  return "satsim.run=" + o.run_id + ";process=" + clean(o.process) + ";scenario=" + clean(o.scenario);
}

bool ParseClaim(const std::string& text, ParticipantClaim* c) {
  if (text.rfind("satsim.run=", 0) != 0) return false;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t end = std::min(text.find(';', pos), text.size());
    const std::string field = text.substr(pos, end - pos);
    const size_t eq = field.find('=');
    if (eq != std::string::npos) {
      const std::string k = field.substr(0, eq), v = field.substr(eq + 1);
      if (k == "satsim.run") c->run_id = v;
      else if (k == "process") c->process = v;
      else if (k == "scenario") c->scenario = v;
    }
    pos = end + 1;
  }
  return true;
}

std::string PrefixHex(const uint8_t* p) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%02x%02x%02x%02x.%02x%02x%02x%02x.%02x%02x%02x%02x", p[0], p[1], p[2], p[3], p[4],
                p[5], p[6], p[7], p[8], p[9], p[10], p[11]);
  return buf;
}

// The QoS of every topic by its kind (docs/runtime.md "QoS"), one rule for writers and readers: reliable,
// volatile, keep-all; paced data best effort, keep-last 4; state transient-local, keep-last 1.
template <class Qos>
void ApplyKind(Qos& q, QosKind kind, bool paced) {
  if (DataSharingOff()) q.data_sharing().off();
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = VOLATILE_DURABILITY_QOS;
  q.history().kind = KEEP_ALL_HISTORY_QOS;
  // Instances are spacecraft ids (the key): a fleet has up to 16 (scenario.cc), the step protocol uses 0. A reader
  // past this limit drops a new instance's samples without a word (a fleet of 8 once stalled at step 0 on 4).
  // Fast DDS wants max_samples >= max_instances * max_samples_per_instance (else no endpoint is created); these
  // are limits, not allocations (64 samples at first, more as needed).
  q.resource_limits().max_instances = 32;
  q.resource_limits().max_samples_per_instance = 50000;
  q.resource_limits().max_samples = 32 * 50000;
  q.resource_limits().allocated_samples = 64;
  if (kind == QosKind::kData && paced) {
    q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = 4;
  }
  if (kind == QosKind::kState) {
    q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = 1;
  }
}

DataWriterQos WriterQos(QosKind kind, bool paced) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  ApplyKind(q, kind, paced);
  q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(30, 0);
  // Synchronous publication: the sample is on the wire when write() returns (lowest latency).
  q.publish_mode().kind = SYNCHRONOUS_PUBLISH_MODE;
  // Each sample sent to a reliable reader starts that reader's NACK-suppression timer unless it is running
  // (Fast DDS 2.9 ReaderProxy::from_unsent_to_status); with the default duration of 0 it fired at once, so every
  // delivery also woke the participant's event thread, which took the writer's lock to walk the reader's whole
  // history (convert_status_on_all_changes). 20 ms: the timer fires at most 50 times a second per reader, and a
  // NACK of a sample younger than 20 ms is answered at the reader's next request instead (a sample is lost only
  // when a reader's shared-memory port is full: a stopped process). The default scenario's loop: 1,044/1,057 ->
  // 1,299/1,349 steps/s (2-orbit cut, same hour), 74 -> 50 context switches per step (docs/runtime.md "Speed").
  q.reliable_writer_qos().times.nackSupressionDuration = eprosima::fastrtps::Duration_t(0, 20000000);
  if (kind == QosKind::kClock || kind == QosKind::kCommand) {
    // A writer that is flushed at the end (the step protocol's StepDone, the recording tap) learns that its
    // last samples arrived from the reader's answer to a heartbeat: Fast DDS's default period (3 s) made a
    // stopped-then-continued process wait 3 s per repair round before it could exit (CI: 10 s, killed).
    q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100000000);
  }
  return q;
}

DataReaderQos ReaderQos(QosKind kind, bool paced) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  ApplyKind(q, kind, paced);
  return q;
}

}  // namespace

// Participant discovery: what every other participant on the domain says of itself (USER_DATA).
class DdsBus::Watcher final : public DomainParticipantListener {
 public:
  void on_participant_discovery(DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    std::array<uint8_t, 12> prefix;
    std::copy(info.info.m_guid.guidPrefix.value, info.info.m_guid.guidPrefix.value + 12, prefix.begin());
    std::lock_guard<std::mutex> lock(mutex_);
    if (info.status == Status::REMOVED_PARTICIPANT || info.status == Status::DROPPED_PARTICIPANT) {
      // Kept: a writer of a participant that has gone may still be named in a later error.
      return;
    }
    const auto& ud = info.info.m_userData.data_vec();
    const std::string text(ud.begin(), ud.end());
    ParticipantClaim c;
    c.name = info.info.m_participantName.to_string();
    c.satsim = ParseClaim(text, &c);
#if HAVE_SECURITY
    // The subject its identity token claims ("/O=satsim/CN=fsw"): believed only once the handshake has
    // authenticated it (onParticipantAuthentication).
    for (const auto& p : info.info.identity_token_.properties()) {
      if (p.name() == "dds.cert.sn") claimed_[prefix] = Rfc2253(p.value());
    }
    if (authenticated_.count(prefix)) c.identity = claimed_[prefix];
#endif
    known_[prefix] = c;
  }
#if HAVE_SECURITY
  void onParticipantAuthentication(DomainParticipant*, eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT) return;
    std::array<uint8_t, 12> prefix;
    std::copy(info.guid.guidPrefix.value, info.guid.guidPrefix.value + 12, prefix.begin());
    std::lock_guard<std::mutex> lock(mutex_);
    authenticated_.insert(prefix);
    auto it = known_.find(prefix);
    if (it != known_.end() && claimed_.count(prefix)) it->second.identity = claimed_[prefix];
  }
#endif
  // OpenSSL's one-line subject "/O=satsim/CN=fsw" as RFC 2253 "CN=fsw,O=satsim" (the last component first).
  static std::string Rfc2253(const std::string& oneline) {
    std::vector<std::string> parts;
    for (size_t p = 0; p < oneline.size();) {
      const size_t q = oneline.find('/', p + 1);
      const std::string part = oneline.substr(p + 1, q == std::string::npos ? std::string::npos : q - p - 1);
      if (!part.empty()) parts.push_back(part);
      if (q == std::string::npos) break;
      p = q;
    }
    std::string out;
    for (auto it = parts.rbegin(); it != parts.rend(); ++it) out += (out.empty() ? "" : ",") + *it;
    return out;
  }
  void SetOwn(const std::array<uint8_t, 12>& prefix, const ParticipantClaim& c) {
    std::lock_guard<std::mutex> lock(mutex_);
    own_prefix_ = prefix;
    own_ = c;
  }
  bool Find(const uint8_t* prefix12, ParticipantClaim* c) const {
    std::array<uint8_t, 12> key;
    std::copy(prefix12, prefix12 + 12, key.begin());
    std::lock_guard<std::mutex> lock(mutex_);
    if (key == own_prefix_) {
      *c = own_;
      return true;
    }
    auto it = known_.find(key);
    if (it == known_.end()) return false;
    *c = it->second;
    return true;
  }
  std::vector<ParticipantClaim> All() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<ParticipantClaim> v;
    for (const auto& [p, c] : known_) v.push_back(c);
    return v;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::array<uint8_t, 12>, ParticipantClaim> known_;
  std::map<std::array<uint8_t, 12>, std::string> claimed_;    // (secured) the subject each identity token claims
  std::set<std::array<uint8_t, 12>> authenticated_;           // (secured) the participants the handshake authenticated
  std::array<uint8_t, 12> own_prefix_{};
  ParticipantClaim own_;
};

namespace {

// Whether every matched reader has acknowledged every sample of `w` within the timeout.
bool Acknowledged(DataWriter* w, double timeout_s) {
  const int64_t ns = static_cast<int64_t>(timeout_s * 1e9);
  return w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(static_cast<int32_t>(ns / 1000000000),
                                                                     static_cast<uint32_t>(ns % 1000000000))) ==
         ReturnCode_t::RETCODE_OK;
}

int MatchedReaders(DataWriter* w) {
  PublicationMatchedStatus st;
  w->get_publication_matched_status(st);
  return st.current_count;
}

class DdsWriter final : public BusWriter {
 public:
  // tap: the process's recording tap, or nullptr; tap_topic: this writer's topic's index in the tap's batches.
  DdsWriter(Publisher* pub, DataWriter* w, DdsBus::Tap* tap = nullptr, uint16_t tap_topic = 0)
      : pub_(pub), w_(w), tap_(tap), tap_topic_(tap_topic) {
    if (tap_) type_ = w_->get_type();
  }
  ~DdsWriter() override { pub_->delete_datawriter(w_); }
  void Write(const void* sample) override {
    if (!w_->write(const_cast<void*>(sample))) {
      throw std::runtime_error("DDS write failed on topic " + w_->get_topic()->get_name());
    }
    if (tap_) {
      // The same serialization the write did: the tap's copy is the sample as the readers got it.
      void* data = const_cast<void*>(sample);
      const uint32_t size = type_->getSerializedSizeProvider(data)();
      if (scratch_.max_size < size) scratch_.reserve(size);
      scratch_.length = 0;
      if (!type_->serialize(data, &scratch_)) {
        throw std::runtime_error("the recording tap cannot serialize a sample of topic " + w_->get_topic()->get_name());
      }
      tap_->Add(tap_topic_, scratch_.data, scratch_.length);
    }
  }
  bool Flush(double timeout_s) override { return Acknowledged(w_, timeout_s); }
  int matched() const override { return MatchedReaders(w_); }

 private:
  Publisher* pub_;
  DataWriter* w_;
  DdsBus::Tap* tap_;
  uint16_t tap_topic_;
  TypeSupport type_;
  eprosima::fastrtps::rtps::SerializedPayload_t scratch_;
};

class DdsReader final : public BusReader, public DataReaderListener {
 public:
  // count_gaps: a best-effort reader counts what it missed; a reliable one misses nothing, and the
  // lockstep readers skip the bookkeeping.
  DdsReader(Bus& bus, const TypeOps& type, SampleSink* sink, bool count_gaps)
      : bus_(bus), type_(type), sink_(sink), scratch_(type.create()), count_gaps_(count_gaps) {}
  ~DdsReader() override {
    if (r_) {
      r_->set_listener(nullptr);
      sub_->delete_datareader(r_);
    }
    type_.destroy(scratch_);
  }
  void Attach(Subscriber* sub, DataReader* r) { sub_ = sub; r_ = r; }
  int matched() const override {
    SubscriptionMatchedStatus st;
    r_->get_subscription_matched_status(st);
    return st.current_count;
  }
  uint64_t lost() const override { return lost_; }
  void on_data_available(DataReader* reader) override {
    if (Take(reader)) bus_.Delivered();   // (no lock held: a host's step loop may carry on here)
  }

 private:
  bool Take(DataReader* reader) {
    SampleInfo info;
    bool any = false;
    std::lock_guard<std::mutex> lock(take_mutex_);
    while (reader->take_next_sample(scratch_, &info) == ReturnCode_t::RETCODE_OK) {
      // Gaps in a writer's sequence numbers: samples this reader never got (best-effort readers only).
      if (count_gaps_) {
        const auto& id = info.sample_identity;
        const uint64_t seq = id.sequence_number().to64long();
        auto [it, first] = last_seq_.try_emplace(id.writer_guid(), seq);
        if (!first) {
          if (seq > it->second + 1) lost_ += seq - it->second - 1;
          if (seq > it->second) it->second = seq;
        }
      }
      if (info.valid_data) {
        WriterId writer;
        const auto& guid = info.sample_identity.writer_guid();
        std::copy(guid.guidPrefix.value, guid.guidPrefix.value + 12, writer.guid.begin());
        std::copy(guid.entityId.value, guid.entityId.value + 4, writer.guid.begin() + 12);
        sink_->OnSampleFrom(scratch_, writer);
        any = true;
      }
    }
    if (any) {
      { std::lock_guard<std::mutex> l(bus_.mutex()); }
      bus_.cv().notify_all();
    }
    return any;
  }

  Bus& bus_;
  const TypeOps& type_;
  SampleSink* sink_;
  void* scratch_;
  std::mutex take_mutex_;
  bool count_gaps_;
  std::map<eprosima::fastrtps::rtps::GUID_t, uint64_t> last_seq_;
  std::atomic<uint64_t> lost_{0};
  Subscriber* sub_ = nullptr;
  DataReader* r_ = nullptr;
};

// The process's frame in one partition, for the start-up's match count and the end's flush; Frames sends on it.
class FrameWriter final : public BusWriter {
 public:
  FrameWriter(Publisher* pub, DataWriter* w, DdsBus::Frames* frames, uint16_t spacecraft)
      : pub_(pub), w_(w), frames_(frames), spacecraft_(spacecraft) {
    frames_->AddOut(spacecraft_, w_);
  }
  ~FrameWriter() override {
    frames_->RemoveOut(spacecraft_);
    pub_->delete_datawriter(w_);
  }
  void Write(const void*) override { throw std::logic_error("a frame is written by SendFrames, not by Write"); }
  bool Flush(double timeout_s) override { return Acknowledged(w_, timeout_s); }
  int matched() const override { return MatchedReaders(w_); }

 private:
  Publisher* pub_;
  DataWriter* w_;
  DdsBus::Frames* frames_;
  uint16_t spacecraft_;
};

// A writer whose samples go into the process's frame; the topic's own DDS writer writes them too, but only while a
// reader outside the run's processes (they read frames) has matched it: a console, `satsim info`, a recorder
// without taps.
class FramedWriter final : public BusWriter {
 public:
  FramedWriter(Publisher* pub, DataWriter* w, const TypeOps& ops, DdsBus::Frames* frames, uint16_t spacecraft,
               DdsBus::Tap* tap, uint16_t tap_topic)
      : pub_(pub), w_(w), ops_(ops), frames_(frames), spacecraft_(spacecraft), tap_(tap), tap_topic_(tap_topic),
        topic_(w->get_topic()->get_name()), type_(w->get_type()) {
    const auto& guid = w_->guid();
    std::copy(guid.guidPrefix.value, guid.guidPrefix.value + 12, self_.guid.begin());
    std::copy(guid.entityId.value, guid.entityId.value + 4, self_.guid.begin() + 12);
  }
  ~FramedWriter() override { pub_->delete_datawriter(w_); }
  void Write(const void* sample) override {
    void* data = const_cast<void*>(sample);
    const uint32_t size = type_->getSerializedSizeProvider(data)();
    if (scratch_.max_size < size) scratch_.reserve(size);
    scratch_.length = 0;
    if (!type_->serialize(data, &scratch_)) throw std::runtime_error("cannot serialize a sample of topic " + topic_);
    if (tap_) tap_->Add(tap_topic_, scratch_.data, scratch_.length);
    frames_->Append(spacecraft_, topic_, ops_.header(sample), scratch_.data, scratch_.length);
    frames_->DeliverLocal(topic_, spacecraft_, sample, self_);
    if (matched() > 0 && !w_->write(data)) throw std::runtime_error("DDS write failed on topic " + topic_);
  }
  bool Flush(double timeout_s) override { return Acknowledged(w_, timeout_s); }
  int matched() const override { return MatchedReaders(w_); }

 private:
  Publisher* pub_;
  DataWriter* w_;
  const TypeOps& ops_;
  DdsBus::Frames* frames_;
  uint16_t spacecraft_;
  DdsBus::Tap* tap_;
  uint16_t tap_topic_;
  std::string topic_;
  TypeSupport type_;
  WriterId self_;
  eprosima::fastrtps::rtps::SerializedPayload_t scratch_;
};

// Reads one process's frames in one partition and hands their samples to the sinks (Frames::Dispatch).
class FrameReader final : public BusReader, public DataReaderListener {
 public:
  FrameReader(DdsBus::Frames* frames, std::string process, const std::vector<std::string>& topics)
      : frames_(frames), process_(std::move(process)), topics_(topics.begin(), topics.end()) {}
  ~FrameReader() override {
    if (r_) {
      r_->set_listener(nullptr);
      sub_->delete_datareader(r_);
    }
  }
  void Attach(Subscriber* sub, DataReader* r) { sub_ = sub; r_ = r; }
  int matched() const override {
    SubscriptionMatchedStatus st;
    r_->get_subscription_matched_status(st);
    return st.current_count;
  }
  void on_data_available(DataReader* reader) override {
    if (Take(reader)) frames_->Delivered();   // (no lock held: a host's step loop may carry on here)
  }

 private:
  bool Take(DataReader* reader) {
    SampleInfo info;
    bool any = false;
    std::lock_guard<std::mutex> lock(take_mutex_);
    while (reader->take_next_sample(&frame_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      any = true;
      WriterId writer;
      const auto& guid = info.sample_identity.writer_guid();
      std::copy(guid.guidPrefix.value, guid.guidPrefix.value + 12, writer.guid.begin());
      std::copy(guid.entityId.value, guid.entityId.value + 4, writer.guid.begin() + 12);
      // (Per writer: a process has one frame writer per partition, two in a partition only for two spacecraft.)
      auto [it, first] = next_seq_.try_emplace(writer.guid, 0);
      if (frame_.seq() != it->second) frames_->Gap(process_, frame_.spacecraft_id(), it->second, frame_.seq());
      it->second = frame_.seq() + 1;
      frames_->Dispatch(frame_, writer, process_, topics_);
    }
    return any;
  }

  DdsBus::Frames* frames_;
  std::string process_;
  std::set<std::string> topics_;
  msg::Frame frame_;
  std::mutex take_mutex_;
  std::map<std::array<uint8_t, 16>, uint64_t> next_seq_;
  Subscriber* sub_ = nullptr;
  DataReader* r_ = nullptr;
};

}  // namespace

bool UsesFrames(const Scenario& sc) {
  if (sc.mode != TimeMode::kLockstep) return false;
  for (const auto& p : sc.Processes()) {
    if (sc.IsExternalProcess(p)) return false;
  }
  const char* env = std::getenv("SATSIM_FRAMES");
  return !(env && std::string(env) == "0");
}

DdsOptions RunToolOptions(const Scenario& sc, const std::string& participant_name, const std::string& run_id) {
  DdsOptions dds;
  dds.domain_id = EffectiveDomainId(sc);
  dds.participant_name = participant_name;
  dds.run_id = run_id;
  dds.scenario = sc.name;
  dds.fleet = sc.fleet();
  dds.discovery = sc.dds.discovery;
  dds.server_host = sc.dds.server_host;
  dds.server_port = sc.dds.server_port;
  dds.paced = sc.mode == TimeMode::kPaced;
  return dds;
}

std::string DdsProfilePath() {
  if (const char* env = std::getenv("SATSIM_DDS_PROFILE"); env && *env) return env;
  if (Readable(SATSIM_INSTALLED_PROFILE)) return SATSIM_INSTALLED_PROFILE;
  return SATSIM_SOURCE_PROFILE;
}

// The participant QoS of the profile in force for `discovery` ("server": satsim_client, else satsim_peers).
static DomainParticipantQos ParticipantQos(const std::string& discovery) {
  LoadProfilesOnce();
  const std::string profile = discovery == "server" ? "satsim_client" : "satsim_peers";
  DomainParticipantQos qos;
  if (DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("DDS profile '" + profile + "' is missing from " + DdsProfilePath());
  }
  return qos;
}

uint64_t SharedMemoryPerParticipant(const std::string& discovery) {
  const DomainParticipantQos qos = ParticipantQos(discovery);
  uint64_t bytes = 0;
  for (const auto& t : qos.transport().user_transports) {
    if (const auto shm = std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(t)) {
      // The segment and Fast DDS's bookkeeping in it (under 1/128 of it), and the port: a queue of
      // port_queue_capacity descriptors under 128 bytes each. (A 4 MiB segment: 4,219,424 and 52,416 bytes in
      // /dev/shm, measured.)
      bytes += shm->segment_size() + shm->segment_size() / 128 + uint64_t{shm->port_queue_capacity()} * 128;
    }
  }
  return bytes;
}

DdsBus::DdsBus(const DdsOptions& given) : options_(WithEnvironment(given)) {
  const DdsOptions& options = options_;
  auto* factory = DomainParticipantFactory::get_instance();
  DomainParticipantQos qos = ParticipantQos(options.discovery);
  qos.name(options.participant_name);
  if (options.discovery == "server") {
    auto& servers = qos.wire_protocol().builtin.discovery_config.m_DiscoveryServers;
    servers.clear();
    eprosima::fastdds::rtps::RemoteServerAttributes server;
    server.ReadguidPrefix(kServerPrefix);
    eprosima::fastrtps::rtps::Locator_t loc;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, ResolveIPv4(options.server_host));
    loc.port = static_cast<uint32_t>(options.server_port);
    loc.kind = LOCATOR_KIND_UDPv4;
    server.metatrafficUnicastLocatorList.push_back(loc);
    servers.push_back(server);
  }
  // Who we are, for the others: the run, the process, the scenario.
  const std::string claim = ClaimText(options);
  qos.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(claim.begin(), claim.end()));
  if (!options.identity_dir.empty()) {
    // Every file checked first (security::LoadIdentity names the one that fails); then Fast DDS's builtin
    // plugins get them. The key's content never passes through here: the plugin reads the file.
    const security::Identity id = security::LoadIdentity(options.identity_dir);
    for (const auto& [name, value] : id.properties) qos.properties().properties().emplace_back(name, value);
    identity_ = id.subject;
  }
  watcher_ = std::make_unique<Watcher>();
  // (StatusMask::none(): the listener hears participant discovery only; data goes to the readers' own.)
  participant_ = factory->create_participant(options.domain_id, qos, watcher_.get(), StatusMask::none());
  if (!participant_) {
    throw std::runtime_error("cannot create the DDS participant (domain " + std::to_string(options.domain_id) + ")" +
                             (identity_.empty() ? std::string()
                                                : " with the identity " + identity_ + " of " + options.identity_dir +
                                                      ": Fast DDS's security plugins refused it (its log says why)"));
  }
  // From here on a failure (an endpoint Fast DDS refuses) must take the participant down before the exception
  // leaves: the destructor does not run for a half-made bus, and the participant's discovery thread would call
  // the freed listener (a fleet's process once died with SIGSEGV instead of its error message).
  try {
    {
      std::array<uint8_t, 12> own;
      const auto& g = participant_->guid().guidPrefix.value;
      std::copy(g, g + 12, own.begin());
      ParticipantClaim c;
      c.name = options.participant_name;
      c.satsim = true;
      c.run_id = options.run_id;
      c.process = options.process;
      c.scenario = options.scenario;
      c.identity = identity_;
      watcher_->SetOwn(own, c);
    }
    // The run's partition: endpoints of other runs (or of no run) never match ours.
    PublisherQos pq = PUBLISHER_QOS_DEFAULT;
    SubscriberQos sq = SUBSCRIBER_QOS_DEFAULT;
    if (!options.run_id.empty()) {
      pq.partition().push_back(RunPartition(options.run_id).c_str());
      sq.partition().push_back(RunPartition(options.run_id).c_str());
    }
    if (options.fleet) {   // (shared endpoints meet every spacecraft's: the wildcard)
      const std::string all = (options.run_id.empty() ? std::string() : RunPartition(options.run_id) + "/") + "sc*";
      if (options.run_id.empty()) {
        pq.partition().push_back("");
        sq.partition().push_back("");
      }
      pq.partition().push_back(all.c_str());
      sq.partition().push_back(all.c_str());
    }
    publisher_ = participant_->create_publisher(pq);
    subscriber_ = participant_->create_subscriber(sq);
    if (!publisher_ || !subscriber_) throw std::runtime_error("cannot create the DDS publisher/subscriber of run " + options.run_id);
    spdlog::debug("DDS participant '{}' on domain {} ({} discovery{})", options.participant_name, options.domain_id,
                  options.discovery, identity_.empty() ? "" : ", secured as " + identity_);
    if (!options.tap_process.empty()) {
      // Reliable, kept until acknowledged: the recorder reads every batch (and the loop never waits for it).
      auto w = CreateWriter(std::string(topics::kRecordTap) + "/" + options.tap_process,
                            MessageTraits<msg::TapBatch>::Ops(), QosKind::kCommand);
      tap_ = std::make_unique<Tap>(std::move(w), options.tap_process, options.tap_period_s, options.tap_readers);
    }
    if (options.frames) {
      if (options.process.empty()) throw std::invalid_argument("a bus with frames needs the process it hosts (DdsOptions::process)");
      frames_ = std::make_unique<Frames>(*this, options.process);
    }
  } catch (...) {
    Teardown();
    throw;
  }
}

bool DdsBus::FinishTap(double timeout_s) { return tap_ ? tap_->Finish(timeout_s) : true; }

bool DdsBus::WriterClaim(const WriterId& writer, ParticipantClaim* claim) const {
  return watcher_->Find(writer.guid.data(), claim);
}

std::string DdsBus::DescribeWriter(const WriterId& writer) const {
  ParticipantClaim c;
  const std::string guid = PrefixHex(writer.guid.data());
  if (!watcher_->Find(writer.guid.data(), &c)) return "an undiscovered participant (GUID prefix " + guid + ")";
  std::string d = "participant '" + c.name + "' (GUID prefix " + guid;
  if (c.satsim) d += ", run '" + c.run_id + "'" + (c.process.empty() ? "" : ", process '" + c.process + "'");
  else d += ", not a satsim participant";
  return d + ")";
}

std::vector<ParticipantClaim> DdsBus::Discovered() const { return watcher_->All(); }

DdsBus::~DdsBus() { Teardown(); }

void DdsBus::Teardown() {
  tap_.reset();
  if (participant_) {
    participant_->set_listener(nullptr);
    participant_->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant_);
    participant_ = nullptr;
  }
  frames_.reset();
}

std::string DdsBus::Refusal(const char* what) const {
  if (identity_.empty()) return "";
  return std::string(": the identity ") + identity_ + " may not " + what + " it (" + options_.identity_dir +
         "/permissions.xml lists what it may)";
}

Topic* DdsBus::GetTopic(const std::string& name, const TypeOps& type) {
  auto it = topics_.find(name);
  if (it != topics_.end()) {
    if (it->second->get_type_name() != type.type_name) {
      throw std::invalid_argument("topic '" + name + "' is used with two types");
    }
    return it->second;
  }
  if (participant_->find_type(type.type_name).empty()) {
    TypeSupport ts(MakeDdsType(type));
    // No type object and no type information in the endpoint announcements: matching is by type name (the
    // DDS 1.4 rule), and every vendor accepts the announcement. Fast DDS 2.9's TYPE_INFORMATION parameter is
    // not XTypes 1.3-conformant (Cyclone DDS rejects every endpoint that carries it: docs/icd.md), and its
    // discovery server crashes on the type objects of types with sequences. Tools that need a type's
    // structure get it from idl/satsim.idl.
    // (SATSIM_DDS_TYPE_INFORMATION=1 announces it as Fast DDS does by default: only to measure what turning it
    // off costs, docs/icd.md; another vendor's program then matches nothing.)
    ts->auto_fill_type_object(false);
    const char* ti = std::getenv("SATSIM_DDS_TYPE_INFORMATION");
    ts->auto_fill_type_information(ti && std::string(ti) == "1");
    if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error(std::string("cannot register DDS type ") + type.type_name);
    }
  }
  Topic* t = participant_->create_topic(name, type.type_name, TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error("cannot create DDS topic " + name + Refusal("read or write"));
  topics_[name] = t;
  return t;
}

// The partition of a fleet's spacecraft: "<run partition>/sc<id>".
static std::string SpacecraftPartition(const std::string& run_id, uint16_t spacecraft) {
  return (run_id.empty() ? std::string() : RunPartition(run_id) + "/") + "sc" + std::to_string(spacecraft);
}

// A fleet spacecraft's publisher or subscriber (made once, in its partition); `make` creates one from its QoS.
template <class Entity, class Qos, class Make>
static Entity* InPartition(std::map<uint16_t, Entity*>& made, uint16_t spacecraft, Qos qos, const std::string& partition,
                           Make make, const char* what) {
  Entity*& e = made[spacecraft];
  if (!e) {
    qos.partition().push_back(partition.c_str());
    e = make(qos);
    if (!e) throw std::runtime_error(std::string("cannot create the DDS ") + what + " of spacecraft " + std::to_string(spacecraft));
  }
  return e;
}

Publisher* DdsBus::PublisherFor(uint16_t spacecraft) {
  if (!options_.fleet || spacecraft == 0) return publisher_;
  return InPartition(spacecraft_publishers_, spacecraft, PUBLISHER_QOS_DEFAULT,
                     SpacecraftPartition(options_.run_id, spacecraft),
                     [&](const PublisherQos& q) { return participant_->create_publisher(q); }, "publisher");
}

Subscriber* DdsBus::SubscriberFor(uint16_t spacecraft) {
  if (!options_.fleet || spacecraft == 0) return subscriber_;
  return InPartition(spacecraft_subscribers_, spacecraft, SUBSCRIBER_QOS_DEFAULT,
                     SpacecraftPartition(options_.run_id, spacecraft),
                     [&](const SubscriberQos& q) { return participant_->create_subscriber(q); }, "subscriber");
}

std::unique_ptr<BusWriter> DdsBus::CreateWriter(const std::string& topic, const TypeOps& type, QosKind qos,
                                                uint16_t spacecraft) {
  Topic* t = GetTopic(topic, type);
  Publisher* pub = PublisherFor(spacecraft);
  DataWriter* w = pub->create_datawriter(t, WriterQos(qos, options_.paced), nullptr, StatusMask::none());
  if (!w) throw std::runtime_error("cannot create DDS writer on " + topic + Refusal("write"));
  if (!tap_) return std::make_unique<DdsWriter>(pub, w);
  return std::make_unique<DdsWriter>(pub, w, tap_.get(), tap_->AddTopic(topic, type.type_name, qos));
}

std::unique_ptr<BusReader> DdsBus::CreateReader(const std::string& topic, const TypeOps& type, QosKind qos,
                                                SampleSink* sink, uint16_t spacecraft) {
  Topic* t = GetTopic(topic, type);
  DataReaderQos rq = ReaderQos(qos, options_.paced);
  if (options_.best_effort_readers && qos != QosKind::kState) {
    rq.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
  }
  auto reader = std::make_unique<DdsReader>(*this, type, sink, rq.reliability().kind == BEST_EFFORT_RELIABILITY_QOS);
  // (Raw readers ask for no inline QoS: a keyed raw sample's instance comes from its key field, RawTopicType::
  // getKey, and other vendors' writers ignore a reader that expects inline QoS.)
  Subscriber* sub = SubscriberFor(spacecraft);
  DataReader* r = sub->create_datareader(t, rq, reader.get(), StatusMask::data_available());
  if (!r) throw std::runtime_error("cannot create DDS reader on " + topic + Refusal("read"));
  reader->Attach(sub, r);
  return reader;
}

std::unique_ptr<BusWriter> DdsBus::CreateFrameWriter(uint16_t spacecraft) {
  if (!frames_) throw std::logic_error("this bus has no frames");
  Topic* t = GetTopic(std::string(topics::kFrame) + "/" + options_.process, MessageTraits<msg::Frame>::Ops());
  Publisher* pub = PublisherFor(spacecraft);
  DataWriter* w = pub->create_datawriter(t, WriterQos(QosKind::kClock, false), nullptr, StatusMask::none());
  if (!w) throw std::runtime_error("cannot create DDS writer on " + t->get_name() + Refusal("write"));
  return std::make_unique<FrameWriter>(pub, w, frames_.get(), spacecraft);
}

std::unique_ptr<BusReader> DdsBus::CreateFrameReader(const std::string& process, uint16_t spacecraft,
                                                     const std::vector<std::string>& written) {
  if (!frames_) throw std::logic_error("this bus has no frames");
  Topic* t = GetTopic(std::string(topics::kFrame) + "/" + process, MessageTraits<msg::Frame>::Ops());
  auto reader = std::make_unique<FrameReader>(frames_.get(), process, written);
  Subscriber* sub = SubscriberFor(spacecraft);
  DataReader* r = sub->create_datareader(t, ReaderQos(QosKind::kClock, false), reader.get(), StatusMask::data_available());
  if (!r) throw std::runtime_error("cannot create DDS reader on " + t->get_name() + Refusal("read"));
  reader->Attach(sub, r);
  return reader;
}

std::unique_ptr<BusWriter> DdsBus::CreateFramedWriter(const std::string& topic, const TypeOps& type, QosKind qos,
                                                      uint16_t spacecraft) {
  if (!frames_) throw std::logic_error("this bus has no frames");
  if (!frames_->HasOut(spacecraft)) {
    throw std::logic_error("framed writer on " + topic + " before the frame of spacecraft " + std::to_string(spacecraft));
  }
  Topic* t = GetTopic(topic, type);
  Publisher* pub = PublisherFor(spacecraft);
  DataWriter* w = pub->create_datawriter(t, WriterQos(qos, options_.paced), nullptr, StatusMask::none());
  if (!w) throw std::runtime_error("cannot create DDS writer on " + topic + Refusal("write"));
  return std::make_unique<FramedWriter>(pub, w, type, frames_.get(), spacecraft, tap_.get(),
                                        tap_ ? tap_->AddTopic(topic, type.type_name, qos) : 0);
}

void DdsBus::AddFramedSink(const std::string& topic, const TypeOps& type, SampleSink* sink, uint16_t spacecraft) {
  if (!frames_) throw std::logic_error("this bus has no frames");
  frames_->AddSink(topic, type, sink, spacecraft);
}

void DdsBus::SendFrames() {
  if (!frames_) return;
  frames_->Send([](DataWriter* w, msg::Frame* f) { return static_cast<bool>(w->write(f)); });
}

uint64_t DdsBus::refused_frame_samples() const { return frames_ ? frames_->refused() : 0; }

}  // namespace satsim::runtime
