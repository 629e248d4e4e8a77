#include "satsim/runtime/dds_bus.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastrtps/utils/IPLocator.h>
#include <spdlog/spdlog.h>
#include <netdb.h>
#include <arpa/inet.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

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

// SATSIM_DISCOVERY_SERVER=host:port puts every participant on that discovery server (containers).
DdsOptions WithEnvironment(DdsOptions o) {
  if (const char* v = std::getenv("SATSIM_DISCOVERY_SERVER")) {
    const std::string s = v;
    const auto colon = s.rfind(':');
    o.discovery = "server";
    o.server_host = colon == std::string::npos ? s : s.substr(0, colon);
    if (colon != std::string::npos) o.server_port = std::stoi(s.substr(colon + 1));
  }
  return o;
}

DataWriterQos WriterQos(QosKind kind, bool paced) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  if (DataSharingOff()) q.data_sharing().off();
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(30, 0);
  q.durability().kind = VOLATILE_DURABILITY_QOS;
  q.history().kind = KEEP_ALL_HISTORY_QOS;
  q.resource_limits().max_samples = 200000;
  q.resource_limits().allocated_samples = 64;
  q.resource_limits().max_instances = 4;
  q.resource_limits().max_samples_per_instance = 50000;
  // Synchronous publication: the sample is on the wire when write() returns (lowest latency).
  q.publish_mode().kind = SYNCHRONOUS_PUBLISH_MODE;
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
  return q;
}

DataReaderQos ReaderQos(QosKind kind, bool paced) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  if (DataSharingOff()) q.data_sharing().off();
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = VOLATILE_DURABILITY_QOS;
  q.history().kind = KEEP_ALL_HISTORY_QOS;
  q.resource_limits().max_samples = 200000;
  q.resource_limits().allocated_samples = 64;
  q.resource_limits().max_instances = 4;
  q.resource_limits().max_samples_per_instance = 50000;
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
  return q;
}

}  // namespace

// The recording tap of a node process (DdsOptions::tap_process): the writers hand it a copy of each sample
// as serialized; a thread of its own writes what has gathered as one TapBatch every period.
class DdsBus::Tap {
 public:
  Tap(std::unique_ptr<BusWriter> writer, std::string process, double period_s)
      : writer_(std::move(writer)), process_(std::move(process)),
        period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(period_s))),
        thread_([this] { Loop(); }) {}
  ~Tap() { Finish(1.0); }

  // A tapped writer's topic: its index in the batches' topic lists (a topic two writers share is listed once).
  uint16_t AddTopic(const std::string& topic, const char* type_name, QosKind qos) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = std::find_if(topics_.begin(), topics_.end(), [&](const msg::TapTopic& t) { return t.topic() == topic; });
    const auto index = static_cast<uint16_t>(it - topics_.begin());
    if (it == topics_.end()) {
      msg::TapTopic t;
      t.topic(topic);
      t.type_name(type_name);
      t.qos(QosKindName(qos));
      topics_.push_back(t);
    }
    return index;
  }

  // On the writer's thread, right after its write: the copy waits in memory for the next batch.
  void Add(uint16_t topic_index, const uint8_t* cdr, uint32_t length) {
    Captured c{topic_index, std::chrono::duration_cast<std::chrono::nanoseconds>(
                           std::chrono::system_clock::now().time_since_epoch()).count(),
               std::vector<uint8_t>(cdr, cdr + length)};
    // As the readers get it: the RTPS layer pads a payload with zeros to a multiple of 4 bytes.
    c.cdr.resize((length + 3u) & ~3u, 0);
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.push_back(std::move(c));
  }

  // The final batch, then the recorder's acknowledgement of every batch.
  bool Finish(double timeout_s) {
    // A recorder still being discovered: give it the time to match, or the final batch reaches nobody.
    const auto match_deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    const bool ever_matched = [this] {
      std::lock_guard<std::mutex> lock(mutex_);
      return matched_once_;
    }();
    // (Once matched, a recorder that has gone is not waited for.)
    while (!ever_matched && writer_->matched() == 0 && std::chrono::steady_clock::now() < match_deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (finished_) return acknowledged_;
      finished_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    acknowledged_ = writer_->matched() == 0 || writer_->Flush(timeout_s);   // no recorder left: nothing to wait for
    if (!acknowledged_) {
      spdlog::warn("recording tap: the recorder has not acknowledged every batch of process '{}' within {:.0f} s "
                   "(is satsim-record running?)", process_, timeout_s);
    }
    return acknowledged_;
  }

 private:
  struct Captured {
    uint16_t topic;
    int64_t wall_ns;
    std::vector<uint8_t> cdr;
  };

  void Loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    // (Not `while (!finished_)`: Finish may come while a batch is being shipped, and the final batch must
    // still go out. The wait returns at once when it already has.)
    while (true) {
      cv_.wait_for(lock, period_, [this] { return finished_; });
      const bool last = finished_;
      // Samples written before the recorder has matched the tap (start-up) wait for it: a batch written
      // to nobody would be lost.
      // (Only until the first match: a recorder that ends later leaves the batches to nobody, and no
      // process keeps a run's samples in memory.)
      if (!last && !matched_once_) {
        if (writer_->matched() == 0) continue;
        matched_once_ = true;
      }
      std::vector<Captured> batch;
      batch.swap(pending_);
      lock.unlock();
      if (!batch.empty() || last) Ship(batch, last);
      lock.lock();
      if (last) return;
    }
  }

  void Ship(std::vector<Captured>& captured, bool last) {
    msg::TapBatch b;
    b.spacecraft_id(0);
    b.header().source_node(process_);
    b.batch_seq(batches_++);
    b.first_sample(samples_);
    b.last(last);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      b.topics(topics_);
    }
    b.samples().reserve(captured.size());
    for (auto& c : captured) {
      msg::TappedSample t;
      t.topic(c.topic);
      t.wall_ns(c.wall_ns);
      t.cdr(std::move(c.cdr));
      b.samples().push_back(std::move(t));
    }
    if (!b.samples().empty()) {
      RawSample last_raw{b.samples().back().cdr()};
      const SampleHeader h = RawHeader(last_raw);
      b.header().sim_time_ns(h.sim_time_ns);
      b.header().step(h.step);
    }
    samples_ += captured.size();
    try {
      writer_->Write(&b);
    } catch (const std::exception& e) {
      spdlog::error("recording tap of process '{}': {} ({} samples not recorded)", process_, e.what(), captured.size());
    }
  }

  std::unique_ptr<BusWriter> writer_;
  const std::string process_;
  const std::chrono::steady_clock::duration period_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Captured> pending_;
  std::vector<msg::TapTopic> topics_;
  bool finished_ = false;
  bool matched_once_ = false;
  bool acknowledged_ = true;
  uint64_t batches_ = 0, samples_ = 0;
  std::thread thread_;   // last: starts once the rest is built
};

namespace {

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
  bool Flush(double timeout_s) override {
    const int64_t ns = static_cast<int64_t>(timeout_s * 1e9);
    return w_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(static_cast<int32_t>(ns / 1000000000),
                                                                        static_cast<uint32_t>(ns % 1000000000))) ==
           ReturnCode_t::RETCODE_OK;
  }
  int matched() const override {
    PublicationMatchedStatus st;
    w_->get_publication_matched_status(st);
    return st.current_count;
  }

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
        sink_->OnSample(scratch_);
        any = true;
      }
    }
    if (any) {
      { std::lock_guard<std::mutex> l(bus_.mutex()); }
      bus_.cv().notify_all();
    }
  }

 private:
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

}  // namespace

std::string DdsProfilePath() {
  if (const char* env = std::getenv("SATSIM_DDS_PROFILE"); env && *env) return env;
  if (Readable(SATSIM_INSTALLED_PROFILE)) return SATSIM_INSTALLED_PROFILE;
  return SATSIM_SOURCE_PROFILE;
}

DdsBus::DdsBus(const DdsOptions& given) : options_(WithEnvironment(given)) {
  const DdsOptions& options = options_;
  LoadProfilesOnce();
  auto* factory = DomainParticipantFactory::get_instance();
  const std::string profile = options.discovery == "server" ? "satsim_client" : "satsim_peers";
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("DDS profile '" + profile + "' is missing from " + DdsProfilePath());
  }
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
  participant_ = factory->create_participant(options.domain_id, qos, nullptr, StatusMask::none());
  if (!participant_) throw std::runtime_error("cannot create the DDS participant (domain " +
                                              std::to_string(options.domain_id) + ")");
  publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  spdlog::debug("DDS participant '{}' on domain {} ({} discovery)", options.participant_name, options.domain_id,
                options.discovery);
  if (!options.tap_process.empty()) {
    // Reliable, kept until acknowledged: the recorder reads every batch (and the loop never waits for it).
    auto w = CreateWriter(std::string(topics::kRecordTap) + "/" + options.tap_process,
                          MessageTraits<msg::TapBatch>::Ops(), QosKind::kCommand);
    tap_ = std::make_unique<Tap>(std::move(w), options.tap_process, options.tap_period_s);
  }
}

bool DdsBus::FinishTap(double timeout_s) { return tap_ ? tap_->Finish(timeout_s) : true; }

DdsBus::~DdsBus() {
  tap_.reset();
  if (participant_) {
    participant_->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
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
    TypeSupport ts(type.make_dds_type());
    // Announce the type information (XTypes type identifiers) but not the full type object: Fast DDS
    // 2.9's discovery server crashes (SIGSEGV in TypeObjectFactory::build_dynamic_type) when it
    // receives the type objects of types with sequences. Tools that need a type's structure get it
    // from the generated code (idl/satsim.idl).
    ts->auto_fill_type_object(false);
    ts->auto_fill_type_information(true);
    if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error(std::string("cannot register DDS type ") + type.type_name);
    }
  }
  Topic* t = participant_->create_topic(name, type.type_name, TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error("cannot create DDS topic " + name);
  topics_[name] = t;
  return t;
}

std::unique_ptr<BusWriter> DdsBus::CreateWriter(const std::string& topic, const TypeOps& type, QosKind qos) {
  Topic* t = GetTopic(topic, type);
  DataWriter* w = publisher_->create_datawriter(t, WriterQos(qos, options_.paced), nullptr, StatusMask::none());
  if (!w) throw std::runtime_error("cannot create DDS writer on " + topic);
  if (!tap_) return std::make_unique<DdsWriter>(publisher_, w);
  return std::make_unique<DdsWriter>(publisher_, w, tap_.get(), tap_->AddTopic(topic, type.type_name, qos));
}

std::unique_ptr<BusReader> DdsBus::CreateReader(const std::string& topic, const TypeOps& type, QosKind qos,
                                                SampleSink* sink) {
  Topic* t = GetTopic(topic, type);
  DataReaderQos rq = ReaderQos(qos, options_.paced);
  if (options_.best_effort_readers && qos != QosKind::kState) {
    rq.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
  }
  auto reader = std::make_unique<DdsReader>(*this, type, sink, rq.reliability().kind == BEST_EFFORT_RELIABILITY_QOS);
  if (type.raw) {
    rq.expects_inline_qos(true);   // keyed topics read raw: the key hash comes inline
  }
  DataReader* r = subscriber_->create_datareader(t, rq, reader.get(), StatusMask::data_available());
  if (!r) throw std::runtime_error("cannot create DDS reader on " + topic);
  reader->Attach(subscriber_, r);
  return reader;
}

}  // namespace satsim::runtime
