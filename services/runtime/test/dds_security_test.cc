// DDS Security on the bus (docs/security.md): participants with identities of one CA authenticate and
// exchange samples; an unauthenticated participant, or one with another CA's certificate, matches nothing;
// an identity whose permissions do not list a topic cannot write it, and the error says so.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "satsim/runtime/dds_bus.h"
#include "satsim/runtime/message_traits.h"
#include "satsim/security/init.h"

using namespace satsim;

namespace {

int TestDomain() {
  const char* d = std::getenv("SATSIM_DOMAIN_ID");
  return d ? std::atoi(d) + 1 : 22;
}

std::string SecurityDir(const std::string& name) {
  const std::string d = std::filesystem::temp_directory_path().string() + "/satsim_dds_security_" + name + "_" +
                        std::to_string(getpid());
  std::filesystem::remove_all(d);
  security::InitSecurityDir(d, {{"sender", "test", {"satsim/tc"}, {}, 0, {}},
                                {"receiver", "test", {}, {"satsim/tc"}, 0, {}},
                                {"observer", "test", {}, {"satsim/tc"}, 0, {}}});
  return d;
}

class Keep final : public runtime::SampleSink {
 public:
  explicit Keep(runtime::Bus& bus) : bus_(bus) {}
  void OnSample(const void* s) override {
    std::lock_guard<std::mutex> l(bus_.mutex());
    got.push_back(*static_cast<const msg::Telecommand*>(s));
  }
  std::vector<msg::Telecommand> got;

 private:
  runtime::Bus& bus_;
};

runtime::DdsOptions Options(const std::string& name, const std::string& identity) {
  runtime::DdsOptions o;
  o.domain_id = TestDomain();
  o.participant_name = name;
  o.run_id = "securitytest" + std::to_string(getpid());   // (ctest -j: another test case is another run)
  o.identity_dir = identity;
  return o;
}

// Waits until both ends have matched (or `s` seconds); true if they did.
bool Matched(runtime::BusWriter& w, runtime::BusReader& r, double s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
  while ((w.matched() < 1 || r.matched() < 1) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return w.matched() >= 1 && r.matched() >= 1;
}

const auto& Ops() { return runtime::MessageTraits<msg::Telecommand>::Ops(); }

}  // namespace

TEST(DdsSecurity, ParticipantsOfOneCaAuthenticateAndExchangeSamples) {
  const std::string d = SecurityDir("ok");
  runtime::DdsBus sender(Options("sender", d + "/sender"));
  runtime::DdsBus receiver(Options("receiver", d + "/receiver"));
  EXPECT_EQ(sender.identity(), "CN=sender,O=satsim");
  Keep keep(receiver);
  auto r = receiver.CreateReader("satsim/tc", Ops(), runtime::QosKind::kCommand, &keep);
  auto w = sender.CreateWriter("satsim/tc", Ops(), runtime::QosKind::kCommand);
  ASSERT_TRUE(Matched(*w, *r, 20));
  msg::Telecommand tc;
  tc.sequence_number(7);
  w->Write(&tc);
  EXPECT_TRUE(w->Flush(10));
  {
    std::unique_lock<std::mutex> l(receiver.mutex());
    receiver.cv().wait_for(l, std::chrono::seconds(10), [&] { return !keep.got.empty(); });
    ASSERT_EQ(keep.got.size(), 1u);
    EXPECT_EQ(keep.got[0].sequence_number(), 7u);
  }
  // Who the sender is, as the receiver authenticated it.
  bool seen = false;
  for (const auto& c : receiver.Discovered()) seen |= c.identity == "CN=sender,O=satsim";
  EXPECT_TRUE(seen);
}

TEST(DdsSecurity, AnUnauthenticatedParticipantAndAnotherCasIdentityMatchNothing) {
  const std::string d = SecurityDir("refused");
  const std::string other = SecurityDir("other_ca");
  runtime::DdsBus receiver(Options("receiver", d + "/receiver"));
  Keep keep(receiver);
  auto r = receiver.CreateReader("satsim/tc", Ops(), runtime::QosKind::kCommand, &keep);
  runtime::DdsBus plain(Options("plain", ""));
  runtime::DdsBus intruder(Options("intruder", other + "/sender"));   // a valid identity, of another CA
  auto wp = plain.CreateWriter("satsim/tc", Ops(), runtime::QosKind::kCommand);
  auto wi = intruder.CreateWriter("satsim/tc", Ops(), runtime::QosKind::kCommand);
  // Positive control: the real sender matches within the same time.
  runtime::DdsBus sender(Options("sender", d + "/sender"));
  auto w = sender.CreateWriter("satsim/tc", Ops(), runtime::QosKind::kCommand);
  ASSERT_TRUE(Matched(*w, *r, 20));
  std::this_thread::sleep_for(std::chrono::seconds(3));
  EXPECT_EQ(wp->matched(), 0);
  EXPECT_EQ(wi->matched(), 0);
  EXPECT_EQ(r->matched(), 1);
  msg::Telecommand tc;
  tc.sequence_number(666);
  wp->Write(&tc);
  wi->Write(&tc);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  {
    std::lock_guard<std::mutex> l(receiver.mutex());
    EXPECT_TRUE(keep.got.empty());
  }
  // Nor can they read what the sender writes (endpoint discovery is protected: they learn of no topic).
  runtime::DdsBus intruder_reader(Options("intruder_reader", other + "/receiver"));
  Keep plain_keep(plain), intruder_keep(intruder_reader);
  auto rp = plain.CreateReader("satsim/tc", Ops(), runtime::QosKind::kCommand, &plain_keep);
  auto ri = intruder_reader.CreateReader("satsim/tc", Ops(), runtime::QosKind::kCommand, &intruder_keep);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  EXPECT_EQ(w->matched(), 1);   // the receiver only (the plain and intruder readers match their own side's writers)
  tc.sequence_number(42);
  w->Write(&tc);
  EXPECT_TRUE(w->Flush(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  {
    std::lock_guard<std::mutex> l(receiver.mutex());
    ASSERT_EQ(keep.got.size(), 1u);
    EXPECT_EQ(keep.got[0].sequence_number(), 42u);
  }
  for (auto* k : {&plain_keep, &intruder_keep}) {
    std::lock_guard<std::mutex> l(k == &plain_keep ? plain.mutex() : intruder_reader.mutex());
    for (const auto& got : k->got) EXPECT_NE(got.sequence_number(), 42u) << "the sender's sample reached an outsider";
  }
  // Their participant announcements are seen (SPDP is plain by the standard), never authenticated.
  // (Another test case may run beside this one with its own CA's "sender": any one authenticated will do.)
  bool sender_authenticated = false;
  for (const auto& c : receiver.Discovered()) {
    if (c.name == "plain" || c.name.rfind("intruder", 0) == 0) {
      EXPECT_EQ(c.identity, "") << c.name;
    }
    if (c.name == "sender" && c.identity == "CN=sender,O=satsim") sender_authenticated = true;
  }
  EXPECT_TRUE(sender_authenticated);
}

TEST(DdsSecurity, AnIdentityCannotWriteATopicItsPermissionsDoNotList) {
  const std::string d = SecurityDir("denied");
  runtime::DdsBus observer(Options("observer", d + "/observer"));
  try {
    observer.CreateWriter("satsim/tc", Ops(), runtime::QosKind::kCommand);
    FAIL() << "the observer got a writer on satsim/tc";
  } catch (const std::exception& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("CN=observer,O=satsim may not write"), std::string::npos) << what;
    EXPECT_NE(what.find("permissions.xml"), std::string::npos) << what;
  }
  Keep keep(observer);
  EXPECT_NO_THROW(observer.CreateReader("satsim/tc", Ops(), runtime::QosKind::kCommand, &keep));
}

TEST(DdsSecurity, ABrokenIdentityStopsTheParticipantNamingTheFile) {
  const std::string d = SecurityDir("broken");
  std::filesystem::remove(d + "/sender/cert.pem");
  try {
    runtime::DdsBus bus(Options("sender", d + "/sender"));
    FAIL() << "a participant without its certificate was made";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(d + "/sender/cert.pem"), std::string::npos) << e.what();
  }
}

// A topic of the signed kind (not the command path), between two participants, the clock's QoS: with
// Fast DDS 2.9's sign-only *payload* protection this never arrived (docs/security.md); the governance
// signs the submessages instead.
TEST(DdsSecurity, ASignedTopicDeliversBetweenParticipantsIntact) {
  const std::string d = std::filesystem::temp_directory_path().string() + "/satsim_dds_security_signed_" +
                        std::to_string(getpid());
  std::filesystem::remove_all(d);
  const std::string topic = "satsim/clock/step_done/x";
  security::InitSecurityDir(d, {{"a", "test", {topic}, {}, 0, {}}, {"b", "test", {}, {topic}, 0, {}}});
  runtime::DdsBus a(Options("a", d + "/a"));
  runtime::DdsBus b(Options("b", d + "/b"));
  const auto& ops = runtime::MessageTraits<msg::StepDone>::Ops();
  struct Sink final : runtime::SampleSink {
    void OnSample(const void* s) override {
      std::lock_guard<std::mutex> l(m);
      got.push_back(*static_cast<const msg::StepDone*>(s));
    }
    std::mutex m;
    std::vector<msg::StepDone> got;
  } sink;
  auto r = b.CreateReader(topic, ops, runtime::QosKind::kClock, &sink);
  auto w = a.CreateWriter(topic, ops, runtime::QosKind::kClock);
  ASSERT_TRUE(Matched(*w, *r, 20));
  msg::StepDone m;
  for (int i = 0; i < 50; ++i) {
    m.header().step(static_cast<uint64_t>(i));
    m.detail(std::string(static_cast<size_t>(i), 'x'));   // every payload length mod 4
    w->Write(&m);
  }
  EXPECT_TRUE(w->Flush(10));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard<std::mutex> l(sink.m);
      if (sink.got.size() >= 50) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::lock_guard<std::mutex> l(sink.m);
  ASSERT_EQ(sink.got.size(), 50u);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(sink.got[i].detail().size(), static_cast<size_t>(i));
}

// A fleet (docs/security.md "Fleets"): the grant of spacecraft 3's process allows its topics only in sc3's
// partition; a writer of it in spacecraft 5's partition, or in the shared ones (which meet every spacecraft's
// readers), is refused by access control; its tap stays in the run's partition.
TEST(DdsSecurity, AFleetSpacecraftsIdentityWritesOnlyInItsSpacecraftsPartition) {
  const std::string d = std::filesystem::temp_directory_path().string() + "/satsim_dds_security_fleet_" +
                        std::to_string(getpid());
  std::filesystem::remove_all(d);
  // (spacecraft 3; its tap run-wide)
  const security::RoleTopics sat3{"sat3_fsw", "test", {"satsim/tc/ack", "satsim/record/tap/sat3_fsw"}, {"satsim/tc"}, 3,
                                  {"satsim/record/tap/sat3_fsw"}};
  security::InitSecurityDir(d, {sat3, {"ground", "test", {}, {"satsim/tc/ack"}, 0, {}}});
  runtime::DdsOptions o3 = Options("sat3_fsw", d + "/sat3_fsw"), og = Options("ground", d + "/ground");
  o3.fleet = og.fleet = true;
  runtime::DdsBus fsw(o3);
  runtime::DdsBus ground(og);
  const auto& ack = runtime::MessageTraits<msg::TelecommandAck>::Ops();
  for (uint16_t other : {uint16_t{5}, uint16_t{0}}) {
    try {
      fsw.CreateWriter("satsim/tc/ack", ack, runtime::QosKind::kCommand, other);
      FAIL() << "sat3_fsw got a writer of satsim/tc/ack in spacecraft " << other << "'s partition";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("CN=sat3_fsw,O=satsim may not write"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(fsw.CreateWriter("satsim/record/tap/sat3_fsw", runtime::MessageTraits<msg::TapBatch>::Ops(),
                                   runtime::QosKind::kCommand));
  // In its own partition it writes, and the shared ground station (every spacecraft's partition) hears it.
  class KeepAcks final : public runtime::SampleSink {
   public:
    explicit KeepAcks(runtime::Bus& bus) : bus_(bus) {}
    void OnSample(const void*) override {
      std::lock_guard<std::mutex> l(bus_.mutex());
      ++got;
    }
    int got = 0;

   private:
    runtime::Bus& bus_;
  } keep(ground);
  auto r = ground.CreateReader("satsim/tc/ack", ack, runtime::QosKind::kCommand, &keep);
  auto w = fsw.CreateWriter("satsim/tc/ack", ack, runtime::QosKind::kCommand, 3);
  ASSERT_TRUE(Matched(*w, *r, 20));
  msg::TelecommandAck a;
  a.spacecraft_id(3);
  w->Write(&a);
  EXPECT_TRUE(w->Flush(10));
  std::unique_lock<std::mutex> l(ground.mutex());
  ground.cv().wait_for(l, std::chrono::seconds(10), [&] { return keep.got > 0; });
  EXPECT_EQ(keep.got, 1);
  l.unlock();
  std::filesystem::remove_all(d);
}
