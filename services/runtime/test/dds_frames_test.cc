// Frames (docs/runtime.md "Frames") on two real DDS participants: what a framed writer writes waits until
// SendFrames, then arrives in order in one frame; the process's own sinks get it at once; a sample on a topic the
// sending process does not write is refused and counted; the sinks learn the frame writer's participant (for the
// host's check of who may write for a node).
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <mutex>
#include <thread>

#include "satsim/runtime/dds_bus.h"
#include "satsim/runtime/message_traits.h"

using namespace satsim;

namespace {

int TestDomain() {
  const char* d = std::getenv("SATSIM_DOMAIN_ID");
  return d ? std::atoi(d) + 2 : 23;
}

class KeepFrom final : public runtime::SampleSink {
 public:
  explicit KeepFrom(runtime::Bus& bus) : bus_(bus) {}
  void OnSample(const void* s) override { OnSampleFrom(s, runtime::WriterId{}); }
  void OnSampleFrom(const void* s, const runtime::WriterId& w) override {
    std::lock_guard<std::mutex> l(bus_.mutex());
    steps.push_back(static_cast<const msg::MagnetorquerActuation*>(s)->header().step());
    writers.push_back(w);
  }
  size_t size() {
    std::lock_guard<std::mutex> l(bus_.mutex());
    return steps.size();
  }
  std::vector<uint64_t> steps;
  std::vector<runtime::WriterId> writers;

 private:
  runtime::Bus& bus_;
};

runtime::DdsOptions Framed(const std::string& process) {
  runtime::DdsOptions o;
  o.domain_id = TestDomain();
  o.participant_name = "frames_" + process;
  o.process = process;
  o.run_id = "framestest";
  o.frames = true;
  return o;
}

bool Eventually(const std::function<bool()>& f, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return f();
}

msg::MagnetorquerActuation Sample(uint64_t step) {
  msg::MagnetorquerActuation m;
  m.header().step(step);
  m.header().source_node("mtb");
  m.m_B()[0] = 0.5 * static_cast<double>(step);
  return m;
}

}  // namespace

TEST(DdsFrames, WritesWaitForSendFramesAndArriveInOrderInOneFrame) {
  runtime::DdsBus wbus(Framed("devices"));
  runtime::DdsBus rbus(Framed("fsw"));
  ASSERT_TRUE(wbus.framed());
  const auto& ops = runtime::MessageTraits<msg::MagnetorquerActuation>::Ops();
  KeepFrom act(rbus), truth(rbus), local(wbus);
  rbus.AddFramedSink("satsim/test/act", ops, &act);
  rbus.AddFramedSink("satsim/test/truth", ops, &truth);
  wbus.AddFramedSink("satsim/test/act", ops, &local);
  // The devices process writes satsim/test/act; satsim/test/truth is not one of its topics.
  auto reader = rbus.CreateFrameReader("devices", 0, {"satsim/test/act"});
  auto frame = wbus.CreateFrameWriter(0);
  auto aw = wbus.CreateFramedWriter("satsim/test/act", ops, runtime::QosKind::kData);
  auto tw = wbus.CreateFramedWriter("satsim/test/truth", ops, runtime::QosKind::kData);
  ASSERT_TRUE(Eventually([&] { return frame->matched() >= 1 && reader->matched() >= 1; }, 20));
  EXPECT_EQ(aw->matched(), 0);   // (nobody reads the topic itself: its readers read the frame)

  for (uint64_t k = 0; k < 3; ++k) {
    const auto m = Sample(k);
    aw->Write(&m);
  }
  const auto forged = Sample(7);
  tw->Write(&forged);
  EXPECT_EQ(local.size(), 3u);   // the process's own sinks at once
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(act.size(), 0u) << "a frame left before SendFrames";
  wbus.SendFrames();
  for (uint64_t k = 3; k < 5; ++k) {
    const auto m = Sample(k);
    aw->Write(&m);
  }
  wbus.SendFrames();
  wbus.SendFrames();   // (nothing new: no frame)
  ASSERT_TRUE(Eventually([&] { return act.size() >= 5; }, 10));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::lock_guard<std::mutex> l(rbus.mutex());
  EXPECT_EQ(act.steps, (std::vector<uint64_t>{0, 1, 2, 3, 4}));
  EXPECT_TRUE(truth.steps.empty()) << "a sample on a topic its process does not write was delivered";
  EXPECT_EQ(rbus.refused_frame_samples(), 1u);
  // The frame writer's participant is the sender's: the host's writer check sees the devices process.
  ASSERT_FALSE(act.writers.empty());
  for (const auto& w : act.writers) {
    runtime::ParticipantClaim c;
    ASSERT_TRUE(rbus.WriterClaim(w, &c)) << rbus.DescribeWriter(w);
    EXPECT_EQ(c.process, "devices");
    EXPECT_EQ(c.name, "frames_devices");
  }
}

// A bus without frames has none of them, and says so rather than dropping a sample.
TEST(DdsFrames, ABusWithoutFramesRefusesTheirEndpoints) {
  runtime::DdsOptions o = Framed("plant");
  o.frames = false;
  runtime::DdsBus bus(o);
  EXPECT_FALSE(bus.framed());
  EXPECT_THROW(bus.CreateFrameWriter(0), std::logic_error);
  EXPECT_THROW(bus.CreateFramedWriter("satsim/test/act", runtime::MessageTraits<msg::MagnetorquerActuation>::Ops(),
                                      runtime::QosKind::kData),
               std::logic_error);
  bus.SendFrames();   // (nothing to send)
}
