// The DDS profile keeps every participant on loopback, and the bus QoS delivers everything.
#include <dirent.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include <fastrtps/utils/IPLocator.h>

#include "satsim/runtime/dds_bus.h"
#include "satsim/runtime/message_traits.h"

using namespace satsim;
using namespace eprosima::fastdds::dds;

namespace {

int TestDomain() {
  const char* d = std::getenv("SATSIM_DOMAIN_ID");
  return d ? std::atoi(d) : 21;
}

// Socket inodes held by this process.
std::set<std::string> SocketInodes() {
  std::set<std::string> out;
  DIR* dir = opendir("/proc/self/fd");
  while (dirent* e = readdir(dir)) {
    char buf[256];
    const std::string p = std::string("/proc/self/fd/") + e->d_name;
    const ssize_t n = readlink(p.c_str(), buf, sizeof buf - 1);
    if (n <= 0) continue;
    buf[n] = 0;
    const std::string l(buf);
    if (l.rfind("socket:[", 0) == 0) out.insert(l.substr(8, l.size() - 9));
  }
  closedir(dir);
  return out;
}

// Local addresses (hex, as /proc/net/udp prints them) of this process's sockets in a /proc/net table.
std::vector<std::string> LocalAddresses(const std::string& table, const std::set<std::string>& inodes) {
  std::vector<std::string> out;
  std::ifstream f(table);
  std::string line;
  std::getline(f, line);
  while (std::getline(f, line)) {
    std::istringstream s(line);
    std::string sl, local, remote, st, txrx, trtm, retr, uid, timeout, inode;
    s >> sl >> local >> remote >> st >> txrx >> trtm >> retr >> uid >> timeout >> inode;
    if (inodes.count(inode)) out.push_back(local.substr(0, local.find(':')));
  }
  return out;
}

// Copies of whatever arrives (the tap's batches, raw samples).
template <class T>
class Keep final : public runtime::SampleSink {
 public:
  explicit Keep(runtime::Bus& bus) : bus_(bus) {}
  void OnSample(const void* s) override {
    std::lock_guard<std::mutex> l(bus_.mutex());
    got.push_back(*static_cast<const T*>(s));
  }
  std::vector<T> got;

 private:
  runtime::Bus& bus_;
};
}  // namespace

TEST(DdsProfile, ParticipantProfilesDisableBuiltinTransportsAndMulticast) {
  runtime::DdsOptions o;
  o.domain_id = TestDomain();
  o.participant_name = "profile_test";
  runtime::DdsBus bus(o);   // loads the profile file
  for (const char* profile : {"satsim_peers", "satsim_client"}) {
    DomainParticipantQos qos;
    ASSERT_EQ(DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(profile, qos),
              eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        << profile;
    EXPECT_FALSE(qos.transport().use_builtin_transports) << profile;
    EXPECT_EQ(qos.transport().user_transports.size(), 2u) << profile;
    EXPECT_TRUE(qos.wire_protocol().builtin.metatrafficMulticastLocatorList.empty()) << profile;
    // Every list the profile gives is non-empty (an empty one would let Fast DDS pick every interface)
    // and names only 127.0.0.1.
    auto expect_loopback = [&](const eprosima::fastrtps::rtps::LocatorList_t& list, const char* what) {
      EXPECT_FALSE(list.empty()) << profile << ": " << what << " is empty";
      for (const auto& loc : list) {
        EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(loc), "127.0.0.1") << profile << ": " << what;
      }
    };
    expect_loopback(qos.wire_protocol().builtin.metatrafficUnicastLocatorList, "metatrafficUnicastLocatorList");
    // No user-data locators in the profile: each transport gives its own (shared memory; UDPv4 on the
    // whitelist only), checked on the wire by AParticipantAnnouncesOnlySharedMemoryAndLoopback.
    EXPECT_TRUE(qos.wire_protocol().default_unicast_locator_list.empty()) << profile;
    EXPECT_TRUE(qos.wire_protocol().default_multicast_locator_list.empty()) << profile;
    if (std::string(profile) == "satsim_peers") {
      expect_loopback(qos.wire_protocol().builtin.initialPeersList, "initialPeersList");
    } else {
      const auto& servers = qos.wire_protocol().builtin.discovery_config.m_DiscoveryServers;
      ASSERT_EQ(servers.size(), 1u) << profile;
      expect_loopback(servers.front().metatrafficUnicastLocatorList, "the discovery server's locators");
    }
  }
}

TEST(DdsProfile, EverySocketOfAParticipantIsOnLoopback) {
  runtime::DdsOptions o;
  o.domain_id = TestDomain();
  o.participant_name = "socket_test";
  runtime::DdsBus bus(o);
  auto w = bus.CreateWriter("satsim/test/sockets", runtime::MessageTraits<msg::MagnetorquerActuation>::Ops(),
                            runtime::QosKind::kData);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto inodes = SocketInodes();
  const auto v4 = LocalAddresses("/proc/net/udp", inodes);
  EXPECT_FALSE(v4.empty()) << "the participant should have UDP sockets on 127.0.0.1";
  for (const auto& a : v4) EXPECT_EQ(a, "0100007F") << "UDP socket bound to a non-loopback address";
  EXPECT_TRUE(LocalAddresses("/proc/net/udp6", inodes).empty()) << "no IPv6 sockets expected";
  for (const auto& a : LocalAddresses("/proc/net/tcp", inodes)) EXPECT_EQ(a, "0100007F");
}

// What a participant tells the others, as another participant of the domain discovers it: its user data
// through shared memory (so two processes of this host never pass samples through the network stack), any
// UDPv4 locator on 127.0.0.1; discovery on 127.0.0.1; no multicast locator at all. (With the profile's old
// defaultUnicastLocatorList of UDPv4 127.0.0.1 this test fails: no shared-memory locator.)
TEST(DdsProfile, AParticipantAnnouncesOnlySharedMemoryAndLoopback) {
  struct Seen final : public DomainParticipantListener {
    void on_participant_discovery(DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
      if (info.status != eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
      if (info.info.m_participantName.to_string() != "announce_test") return;
      std::lock_guard<std::mutex> l(m);
      data = info.info.default_locators;
      meta = info.info.metatraffic_locators;
      seen = true;
      cv.notify_all();
    }
    std::mutex m;
    std::condition_variable cv;
    bool seen = false;
    eprosima::fastrtps::rtps::RemoteLocatorList data, meta;
  } seen;
  runtime::DdsOptions o;
  o.domain_id = TestDomain();
  o.participant_name = "announce_test";
  runtime::DdsBus bus(o);   // loads the profiles too
  DomainParticipantQos qos;
  ASSERT_EQ(DomainParticipantFactory::get_instance()->get_participant_qos_from_profile("satsim_peers", qos),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  qos.name("announce_observer");
  DomainParticipant* observer = DomainParticipantFactory::get_instance()->create_participant(
      TestDomain(), qos, &seen, StatusMask::none());
  ASSERT_NE(observer, nullptr);
  {
    std::unique_lock<std::mutex> l(seen.m);
    seen.cv.wait_for(l, std::chrono::seconds(10), [&] { return seen.seen; });
  }
  DomainParticipantFactory::get_instance()->delete_participant(observer);
  ASSERT_TRUE(seen.seen) << "the observer never discovered the participant";
  int shm = 0, udp = 0;
  for (const auto& loc : seen.data.unicast) {
    if (loc.kind == LOCATOR_KIND_SHM) {
      ++shm;
    } else {
      EXPECT_EQ(loc.kind, LOCATOR_KIND_UDPv4) << "user data locator of another kind";
      EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(loc), "127.0.0.1") << "user data locator";
      ++udp;
    }
  }
  // (Fast DDS 2.9 announces no UDP loopback locator for user data beside a shared-memory one: udp is 0 here.
  // Programs without Fast DDS's shared memory, e.g. the Cyclone DDS drivers of Interop.*, still reach it.)
  EXPECT_GE(shm, 1) << "no shared-memory locator: samples between processes of this host would go through UDP ("
                    << udp << " UDPv4 127.0.0.1 locators)";
  EXPECT_TRUE(seen.data.multicast.empty()) << "a user data multicast locator";
  EXPECT_TRUE(seen.meta.multicast.empty()) << "a discovery multicast locator";
  EXPECT_FALSE(seen.meta.unicast.empty());
  for (const auto& loc : seen.meta.unicast) {
    EXPECT_EQ(loc.kind, LOCATOR_KIND_UDPv4);
    EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(loc), "127.0.0.1") << "discovery locator";
  }
}

// RELIABLE + KEEP_ALL (the lockstep data QoS): a burst of 20,000 samples arrives complete and in order.
TEST(DdsProfile, ReliableKeepAllDeliversEverySampleInOrder) {
  runtime::DdsOptions o;
  o.domain_id = TestDomain();
  o.participant_name = "qos_writer";
  runtime::DdsBus wbus(o);
  o.participant_name = "qos_reader";
  runtime::DdsBus rbus(o);
  Keep<msg::MagnetorquerActuation> c(rbus);
  const auto& ops = runtime::MessageTraits<msg::MagnetorquerActuation>::Ops();
  auto r = rbus.CreateReader("satsim/test/burst", ops, runtime::QosKind::kData, &c);
  auto w = wbus.CreateWriter("satsim/test/burst", ops, runtime::QosKind::kData);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while ((w->matched() < 1 || r->matched() < 1) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GE(w->matched(), 1);
  const int n = 20000;
  msg::MagnetorquerActuation m;
  m.header().source_node("qos_writer");
  for (int i = 0; i < n; ++i) {
    m.header().step(static_cast<uint64_t>(i));
    w->Write(&m);
  }
  EXPECT_TRUE(w->Flush(20.0));
  std::unique_lock<std::mutex> l(rbus.mutex());
  rbus.cv().wait_for(l, std::chrono::seconds(10), [&] { return c.got.size() >= static_cast<size_t>(n); });
  ASSERT_EQ(c.got.size(), static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) ASSERT_EQ(c.got[i].header().step(), static_cast<uint64_t>(i));
}

// A recording tap (docs/recording.md): every write, also those before the recorder matched the tap, reaches
// the tap's reader in order, byte for byte as the topic's readers got it, in numbered batches ending with `last`.
TEST(DdsProfile, TapCopiesEveryWriteAsTheReadersGetIt) {
  runtime::DdsOptions o;
  o.domain_id = TestDomain();
  o.participant_name = "tap_writer";
  o.tap_process = "tapped_process";
  // Batches every millisecond: the tap is shipping most of the time, so the end (FinishTap) comes during a
  // shipment as often as not, and the final batch must go out all the same.
  o.tap_period_s = 0.001;
  runtime::DdsBus wbus(o);
  EXPECT_TRUE(wbus.tapped());
  o.participant_name = "tap_reader";
  o.tap_process.clear();
  runtime::DdsBus rbus(o);
  const auto& ops = runtime::MessageTraits<msg::MagnetorquerActuation>::Ops();
  Keep<runtime::RawSample> raw(rbus);
  auto r = rbus.CreateReader("satsim/test/tapped", ops.raw_ops(), runtime::QosKind::kData, &raw);
  auto w = wbus.CreateWriter("satsim/test/tapped", ops, runtime::QosKind::kData);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while ((w->matched() < 1 || r->matched() < 1) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GE(w->matched(), 1);
  msg::MagnetorquerActuation m;
  m.header().source_node("tap_writer_node");
  const int n = 1000, before_match = 10;
  auto write = [&](int i) {
    m.header().step(static_cast<uint64_t>(i));
    m.header().sim_time_ns(i * 1000);
    w->Write(&m);
  };
  for (int i = 0; i < before_match; ++i) write(i);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));   // several tap periods: nothing may be lost
  Keep<msg::TapBatch> batches(rbus);
  auto tr = rbus.CreateReader("satsim/record/tap/tapped_process", runtime::MessageTraits<msg::TapBatch>::Ops(),
                              runtime::QosKind::kCommand, &batches);
  while (tr->matched() < 1 && std::chrono::steady_clock::now() < deadline + std::chrono::seconds(10)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (int i = before_match; i < n; ++i) write(i);
  EXPECT_TRUE(wbus.FinishTap(10.0));   // right after the last write: the tap is likely shipping a batch
  EXPECT_TRUE(w->Flush(10.0));
  std::unique_lock<std::mutex> l(rbus.mutex());
  rbus.cv().wait_for(l, std::chrono::seconds(10), [&] { return !batches.got.empty() && batches.got.back().last(); });
  ASSERT_FALSE(batches.got.empty());
  EXPECT_TRUE(batches.got.back().last());
  ASSERT_EQ(raw.got.size(), static_cast<size_t>(n));
  uint64_t next = 0, seq = 0;
  size_t k = 0;
  for (const auto& b : batches.got) {
    EXPECT_EQ(b.batch_seq(), seq++);
    EXPECT_EQ(b.first_sample(), next);
    ASSERT_EQ(b.topics().size(), 1u);
    EXPECT_EQ(b.topics()[0].topic(), "satsim/test/tapped");
    EXPECT_EQ(b.topics()[0].type_name(), "satsim::msg::MagnetorquerActuation");
    EXPECT_EQ(b.topics()[0].qos(), "data");
    for (const auto& s : b.samples()) {
      ASSERT_LT(k, raw.got.size());
      EXPECT_EQ(s.topic(), 0);
      EXPECT_EQ(s.cdr(), raw.got[k].cdr) << "sample " << k;
      ++k;
    }
    next += b.samples().size();
  }
  EXPECT_EQ(k, static_cast<size_t>(n));
}

// Whether `r` has matched `n` writers within 20 s.
static bool ReaderMatched(runtime::BusReader& r, int n) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (r.matched() < n && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return r.matched() >= n;
}

// A tap of `process` shipping every 5 ms that waits for two readers, and a reader's options, on the test domain.
static runtime::DdsOptions TapOfTwo(const std::string& process) {
  runtime::DdsOptions o;
  o.domain_id = TestDomain();
  o.participant_name = "tap_writer";
  o.tap_process = process;
  o.tap_period_s = 0.005;
  o.tap_readers = 2;
  return o;
}
static runtime::DdsOptions TapReaderOptions() {
  runtime::DdsOptions o;
  o.domain_id = TestDomain();
  o.participant_name = "tap_reader";
  return o;
}

// A tap told to wait for two readers (the recorder and the launcher's console: DdsOptions::tap_readers) ships
// nothing while only one has matched, so neither misses the first batch: CI once saw the console match first and
// the recorder lack a process's first 1,466 samples.
TEST(DdsProfile, ATapWaitsForEveryReaderItIsToldOfBeforeItsFirstBatch) {
  runtime::DdsBus wbus(TapOfTwo("tapped_twice"));
  const runtime::DdsOptions o = TapReaderOptions();
  runtime::DdsBus console(o), recorder(o);
  const auto& ops = runtime::MessageTraits<msg::MagnetorquerActuation>::Ops();
  auto w = wbus.CreateWriter("satsim/test/tapped_twice", ops, runtime::QosKind::kData);
  msg::MagnetorquerActuation m;
  m.header().source_node("tap_writer_node");
  const auto write = [&](int i) {
    m.header().step(static_cast<uint64_t>(i));
    w->Write(&m);
  };
  const auto& batch_ops = runtime::MessageTraits<msg::TapBatch>::Ops();
  const std::string topic = "satsim/record/tap/tapped_twice";
  Keep<msg::TapBatch> first(console), second(recorder);
  auto r1 = console.CreateReader(topic, batch_ops, runtime::QosKind::kCommand, &first);
  ASSERT_TRUE(ReaderMatched(*r1, 1));
  for (int i = 0; i < 10; ++i) write(i);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));   // 60 tap periods with one reader matched
  {
    std::lock_guard<std::mutex> l(console.mutex());
    EXPECT_TRUE(first.got.empty()) << first.got.size() << " batches shipped to the first reader alone";
  }
  auto r2 = recorder.CreateReader(topic, batch_ops, runtime::QosKind::kCommand, &second);
  ASSERT_TRUE(ReaderMatched(*r2, 1));
  for (int i = 10; i < 20; ++i) write(i);
  EXPECT_TRUE(wbus.FinishTap(10.0));
  for (auto* k : {&first, &second}) {
    runtime::Bus& bus = k == &first ? static_cast<runtime::Bus&>(console) : recorder;
    std::unique_lock<std::mutex> l(bus.mutex());
    bus.cv().wait_for(l, std::chrono::seconds(10), [&] { return !k->got.empty() && k->got.back().last(); });
    ASSERT_FALSE(k->got.empty());
    EXPECT_EQ(k->got.front().first_sample(), 0u);   // the first batch, with the samples written before the match
    size_t samples = 0;
    for (const auto& b : k->got) samples += b.samples().size();
    EXPECT_EQ(samples, 20u);
  }
}

// The same tap when its second reader never comes (a console that died before it matched): after the grace of
// five seconds it ships to the one it has, which gets every sample, and its end does not wait for the other.
TEST(DdsProfile, ATapWhoseOtherReaderNeverComesShipsAfterTheGrace) {
  runtime::DdsBus wbus(TapOfTwo("tapped_alone"));
  const runtime::DdsOptions o = TapReaderOptions();
  runtime::DdsBus recorder(o);
  auto w = wbus.CreateWriter("satsim/test/tapped_alone", runtime::MessageTraits<msg::MagnetorquerActuation>::Ops(),
                             runtime::QosKind::kData);
  Keep<msg::TapBatch> got(recorder);
  auto r = recorder.CreateReader("satsim/record/tap/tapped_alone", runtime::MessageTraits<msg::TapBatch>::Ops(),
                                 runtime::QosKind::kCommand, &got);
  ASSERT_TRUE(ReaderMatched(*r, 1));
  msg::MagnetorquerActuation m;
  for (int i = 0; i < 10; ++i) {
    m.header().step(static_cast<uint64_t>(i));
    w->Write(&m);
  }
  const auto t0 = std::chrono::steady_clock::now();
  {
    std::unique_lock<std::mutex> l(recorder.mutex());
    EXPECT_TRUE(recorder.cv().wait_for(l, std::chrono::seconds(20), [&] { return !got.got.empty(); }));
  }
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(waited, 4.0);   // not before the grace (the clock started after the match, within it)
  EXPECT_TRUE(wbus.FinishTap(30.0));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 15.0);
  std::lock_guard<std::mutex> l(recorder.mutex());
  size_t samples = 0;
  for (const auto& b : got.got) samples += b.samples().size();
  EXPECT_EQ(samples, 10u);
  EXPECT_EQ(got.got.front().first_sample(), 0u);
}
