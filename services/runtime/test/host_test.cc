// The step protocol on the in-process bus: delivery order, lookahead, multi-rate schedules, failures.
// (The same Host runs over DDS in tests/integration.)
#include <gtest/gtest.h>

#include <map>

#include "satsim/runtime/host.h"
#include "satsim/runtime/inprocess_bus.h"
#include "satsim/runtime/topics.h"

using namespace satsim;
using namespace satsim::runtime;

namespace {

constexpr int64_t kSec = 1'000'000'000LL;
constexpr const char* kTopicP = "test/p";
constexpr const char* kTopicC = "test/c";

// Writes one sample per run (value = its step) on `topic`, every `period` seconds.
class Producer : public Node {
 public:
  Producer(std::string name, const char* topic, int64_t period) : Node(std::move(name), 1), period_(period) {
    out_ = &DeclareOutput<msg::MagnetorquerActuation>("out", topic);
  }
  int64_t Step(const StepContext& ctx) override {
    times.push_back(ctx.t_ns);
    msg::MagnetorquerActuation m;
    m.m_B()[0] = static_cast<double>(ctx.step);
    out_->Write(m);
    if (throw_at >= 0 && ctx.step == static_cast<uint64_t>(throw_at)) throw std::runtime_error("sensor on fire");
    return ctx.t_ns + period_;
  }
  std::vector<int64_t> times;
  int64_t throw_at = -1;

 private:
  int64_t period_;
  Output<msg::MagnetorquerActuation>* out_;
};

// Records, at each of its steps, the steps of the samples it received.
class Consumer : public Node {
 public:
  Consumer(std::string name, const char* topic, int64_t period) : Node(std::move(name), 1), period_(period) {
    in_ = &DeclareInput<msg::MagnetorquerActuation>("in", topic);
  }
  int64_t Step(const StepContext& ctx) override {
    auto& seen = received[ctx.step];
    for (const auto& s : in_->samples()) seen.push_back(s.header().step());
    return ctx.t_ns + period_;
  }
  std::map<uint64_t, std::vector<uint64_t>> received;

 private:
  int64_t period_;
  Input<msg::MagnetorquerActuation>* in_;
};

NodeSpec Spec(const std::string& name, const std::string& kind, bool lookahead = false) {
  NodeSpec s;
  s.name = name;
  s.kind = kind;
  s.process = name;
  s.lookahead = lookahead;
  return s;
}

Scenario MakeScenario(std::vector<NodeSpec> nodes, int64_t duration_ns) {
  Scenario s;
  s.file = "host_test";
  s.name = "host_test";
  s.duration_ns = duration_ns;
  s.nodes = std::move(nodes);
  return s;
}

struct Run {
  Scenario scenario;
  InProcessBus bus;
  std::unique_ptr<Host> host;
  int rc = -1;
};

std::unique_ptr<Run> Execute(Scenario sc, std::vector<std::unique_ptr<Node>> nodes) {
  auto run = std::make_unique<Run>();
  run->scenario = std::move(sc);
  std::set<std::string> all;
  for (const auto& n : run->scenario.nodes) all.insert(n.name);
  run->host = std::make_unique<Host>(run->scenario, std::move(nodes), all, run->bus, HostOptions{"test", ""});
  run->rc = run->host->Run();
  return run;
}

// A clock, a producer p and a consumer c of p, all every second; *consumer: c.
std::vector<std::unique_ptr<Node>> ClockProducerConsumer(Consumer** consumer) {
  auto c = std::make_unique<Consumer>("c", kTopicP, kSec);
  *consumer = c.get();
  std::vector<std::unique_ptr<Node>> nodes;
  nodes.push_back(std::make_unique<Producer>("plant", "test/clock", kSec));
  nodes.push_back(std::make_unique<Producer>("p", kTopicP, kSec));
  nodes.push_back(std::move(c));
  return nodes;
}

}  // namespace

// A consumer after its producer sees the producer's sample of the same step.
TEST(Host, ProducerBeforeConsumerDeliversWithinTheStep) {
  Consumer* cp = nullptr;
  std::vector<std::unique_ptr<Node>> nodes = ClockProducerConsumer(&cp);
  auto run = Execute(MakeScenario({Spec("plant", "plant"), Spec("p", "x"), Spec("c", "y")}, 5 * kSec), std::move(nodes));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  ASSERT_EQ(cp->received.size(), 6u);
  for (uint64_t k = 0; k <= 5; ++k) EXPECT_EQ(cp->received[k], std::vector<uint64_t>{k}) << "step " << k;
}

// runtime.max_speed holds the clock back (here 4 sim seconds per wall second: 2 s for 8 s of sim time), and what the
// nodes receive is the same as at full speed.
TEST(Host, AMaxSpeedHoldsTheLoopToItAndChangesNothingElse) {
  std::map<uint64_t, std::vector<uint64_t>> received[2];
  double wall_s[2] = {0, 0};
  for (int limited = 0; limited < 2; ++limited) {
    Consumer* cp = nullptr;
    std::vector<std::unique_ptr<Node>> nodes = ClockProducerConsumer(&cp);
    Scenario sc = MakeScenario({Spec("plant", "plant"), Spec("p", "x"), Spec("c", "y")}, 8 * kSec);
    sc.max_speed = limited ? 4.0 : 0.0;
    auto run = Execute(std::move(sc), std::move(nodes));
    ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
    received[limited] = cp->received;
    wall_s[limited] = run->host->loop_wall_s();
  }
  EXPECT_EQ(received[0], received[1]);
  EXPECT_GE(wall_s[1], 2.0 - 0.01);
  EXPECT_LT(wall_s[0], 1.0);   // (without the limit: milliseconds)
}

// With lookahead the producer's outputs take effect at the next step.
TEST(Host, LookaheadProducerDeliversAtTheNextStep) {
  std::vector<std::unique_ptr<Node>> nodes;
  nodes.push_back(std::make_unique<Producer>("plant", "test/clock", kSec));
  nodes.push_back(std::make_unique<Producer>("p", kTopicP, kSec));
  auto c = std::make_unique<Consumer>("c", kTopicP, kSec);
  Consumer* cp = c.get();
  nodes.push_back(std::move(c));
  auto run = Execute(MakeScenario({Spec("plant", "plant"), Spec("p", "x", true), Spec("c", "y")}, 5 * kSec),
                     std::move(nodes));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  EXPECT_TRUE(cp->received[0].empty());
  for (uint64_t k = 1; k <= 5; ++k) EXPECT_EQ(cp->received[k], std::vector<uint64_t>{k - 1}) << "step " << k;
}

// A consumer placed before its producer in the order gets the previous step's sample.
TEST(Host, ConsumerBeforeProducerSeesThePreviousStep) {
  std::vector<std::unique_ptr<Node>> nodes;
  nodes.push_back(std::make_unique<Producer>("plant", "test/clock", kSec));
  auto c = std::make_unique<Consumer>("c", kTopicP, kSec);
  Consumer* cp = c.get();
  nodes.push_back(std::move(c));
  nodes.push_back(std::make_unique<Producer>("p", kTopicP, kSec));
  auto run = Execute(MakeScenario({Spec("plant", "plant"), Spec("c", "y"), Spec("p", "x")}, 3 * kSec), std::move(nodes));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  EXPECT_TRUE(cp->received[0].empty());
  for (uint64_t k = 1; k <= 3; ++k) EXPECT_EQ(cp->received[k], std::vector<uint64_t>{k - 1});
}

// The clock steps only at the times some node asked for: the plant asks for 10 s after each of its
// steps (it runs at every step), the controller every 16 s, the run lasts 64 s.
TEST(Host, MultiRateSchedulesCostOnlyTheStepsTheyNeed) {
  auto clock = std::make_unique<Producer>("plant", "test/clock", 10 * kSec);
  Producer* clock_p = clock.get();
  auto slow = std::make_unique<Producer>("slow", kTopicP, 16 * kSec);
  Producer* slow_p = slow.get();
  auto c = std::make_unique<Consumer>("c", kTopicP, 1000 * kSec);   // runs at step 0 only (1000 s > 64 s)
  std::vector<std::unique_ptr<Node>> nodes;
  nodes.push_back(std::move(clock));
  nodes.push_back(std::move(slow));
  nodes.push_back(std::move(c));
  auto run = Execute(MakeScenario({Spec("plant", "plant"), Spec("slow", "x"), Spec("c", "y")}, 64 * kSec),
                     std::move(nodes));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  const std::vector<int64_t> expected_clock = {0, 10, 16, 26, 32, 42, 48, 58, 64};
  std::vector<int64_t> clock_s, slow_s;
  for (int64_t t : clock_p->times) clock_s.push_back(t / kSec);
  for (int64_t t : slow_p->times) slow_s.push_back(t / kSec);
  EXPECT_EQ(clock_s, expected_clock);
  EXPECT_EQ(slow_s, (std::vector<int64_t>{0, 16, 32, 48, 64}));
  EXPECT_EQ(run->host->steps(), expected_clock.size());
}

// Samples written between two runs of a slow consumer queue up: none is dropped, order kept.
TEST(Host, NothingIsDroppedBetweenRunsOfASlowConsumer) {
  std::vector<std::unique_ptr<Node>> nodes;
  nodes.push_back(std::make_unique<Producer>("plant", "test/clock", kSec));
  nodes.push_back(std::make_unique<Producer>("p", kTopicP, kSec));
  auto c = std::make_unique<Consumer>("c", kTopicP, 4 * kSec);
  Consumer* cp = c.get();
  nodes.push_back(std::move(c));
  auto run = Execute(MakeScenario({Spec("plant", "plant"), Spec("p", "x"), Spec("c", "y")}, 8 * kSec), std::move(nodes));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  EXPECT_EQ(cp->received[0], (std::vector<uint64_t>{0}));
  EXPECT_EQ(cp->received[4], (std::vector<uint64_t>{1, 2, 3, 4}));
  EXPECT_EQ(cp->received[8], (std::vector<uint64_t>{5, 6, 7, 8}));
}

TEST(Host, AFailingNodeAbortsTheRunWithItsReason) {
  std::vector<std::unique_ptr<Node>> nodes;
  nodes.push_back(std::make_unique<Producer>("plant", "test/clock", kSec));
  auto p = std::make_unique<Producer>("p", kTopicP, kSec);
  p->throw_at = 3;
  nodes.push_back(std::move(p));
  nodes.push_back(std::make_unique<Consumer>("c", kTopicP, kSec));
  auto run = Execute(MakeScenario({Spec("plant", "plant"), Spec("p", "x"), Spec("c", "y")}, 10 * kSec),
                     std::move(nodes));
  EXPECT_EQ(run->rc, 1);
  EXPECT_NE(run->host->abort_reason().find("node 'p' failed at step 3: sensor on fire"), std::string::npos)
      << run->host->abort_reason();
  EXPECT_EQ(run->host->reports().at("p").status, "failed");
  EXPECT_LE(run->host->steps(), 4u);
}

// A sample from a node the scenario does not know is dropped (and logged), the run goes on.
TEST(Host, SamplesFromUnknownNodesAreDropped) {
  Scenario sc = MakeScenario({Spec("plant", "plant"), Spec("c", "y")}, 2 * kSec);
  InProcessBus bus;
  std::vector<std::unique_ptr<Node>> nodes;
  nodes.push_back(std::make_unique<Producer>("plant", kTopicC, kSec));
  auto c = std::make_unique<Consumer>("c", kTopicP, kSec);
  Consumer* cp = c.get();
  nodes.push_back(std::move(c));
  Host host(sc, std::move(nodes), {"plant", "c"}, bus, HostOptions{"test", ""});
  auto intruder = bus.CreateWriter(kTopicP, MessageTraits<msg::MagnetorquerActuation>::Ops(), QosKind::kData);
  msg::MagnetorquerActuation m;
  m.header().source_node("intruder");
  intruder->Write(&m);
  EXPECT_EQ(host.Run(), 0) << host.abort_reason();
  EXPECT_EQ(cp->received.size(), 3u);   // the consumer stepped at 0, 1 and 2 s, and heard nothing
  for (const auto& [k, v] : cp->received) EXPECT_TRUE(v.empty()) << "step " << k;
}

// An output declared one-sample-per-step that writes nothing fails the node (consumers rely on it).
class Forgetful : public Node {
 public:
  Forgetful() : Node("f", 1) {
    DeclareOutput<msg::MagnetorquerActuation>("out", kTopicP, QosKind::kData, OutputRate::kEveryStep);
  }
  int64_t Step(const StepContext& ctx) override { return ctx.t_ns + kSec; }
};

TEST(Host, EveryStepOutputsAreEnforced) {
  std::vector<std::unique_ptr<Node>> nodes;
  nodes.push_back(std::make_unique<Producer>("plant", "test/clock", kSec));
  nodes.push_back(std::make_unique<Forgetful>());
  auto run = Execute(MakeScenario({Spec("plant", "plant"), Spec("f", "x")}, 3 * kSec), std::move(nodes));
  EXPECT_EQ(run->rc, 1);
  EXPECT_NE(run->host->abort_reason().find("declared one sample per step but 0 were written"), std::string::npos)
      << run->host->abort_reason();
}

// A node that runs at every step (RunEveryStep) asks for no step itself, yet runs whenever anyone runs:
// the plant every 10 s, a controller every 16 s; the follower also asks for one step of its own at 5 s.
class Follower : public Node {
 public:
  Follower() : Node("follower", 1) { RunEveryStep(); }
  int64_t Step(const StepContext& ctx) override {
    times.push_back(ctx.t_ns / kSec);
    return ctx.t_ns < 5 * kSec ? 5 * kSec : kNever;
  }
  std::vector<int64_t> times;
};

TEST(Host, EveryStepNodesRunAtEveryStepAndMayAskForStepsOfTheirOwn) {
  auto f = std::make_unique<Follower>();
  Follower* fp = f.get();
  std::vector<std::unique_ptr<Node>> nodes;
  nodes.push_back(std::make_unique<Producer>("plant", "test/clock", 10 * kSec));
  nodes.push_back(std::make_unique<Producer>("slow", kTopicP, 16 * kSec));
  nodes.push_back(std::move(f));
  auto run = Execute(MakeScenario({Spec("plant", "plant"), Spec("slow", "x"), Spec("follower", "y")}, 40 * kSec),
                     std::move(nodes));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  EXPECT_EQ(fp->times, (std::vector<int64_t>{0, 5, 15, 16, 26, 32, 40}));   // the plant asks for 10 s after each step
  EXPECT_EQ(run->host->steps(), 7u);
}

// A sensor sampled every 3 s (one sample per step, a fixed interval) read by a consumer: with AsksFixedInterval its
// completion is implied by its data, so it writes no StepDone (in one process the clock runs it; in another it would
// write one at its first step, to give its interval), and the clock still schedules its steps (0, 3, 6, 9 ...)
// exactly as when it reports each one.
class Sampled : public Node {
 public:
  Sampled(bool fixed) : Node("s", 1) {
    out_ = &DeclareOutput<msg::MagnetorquerActuation>("out", kTopicP, QosKind::kData, OutputRate::kEveryStep);
    if (fixed) AsksFixedInterval();
  }
  int64_t Step(const StepContext& ctx) override {
    msg::MagnetorquerActuation m;
    m.m_B()[0] = static_cast<double>(ctx.step);
    out_->Write(m);
    return ctx.t_ns + (wobble && ctx.step > 0 ? 4 : 3) * kSec;
  }
  bool wobble = false;

 private:
  Output<msg::MagnetorquerActuation>* out_;
};

class DoneCounter : public SampleSink {
 public:
  void OnSample(const void* s) override {
    const auto& d = *static_cast<const msg::StepDone*>(s);
    if (d.header().source_node() == "s" && d.state() == msg::NODE_OK) steps.push_back(d.header().step());
  }
  std::vector<uint64_t> steps;
};

TEST(Host, ANodeWhoseDataImplyItsStepsWritesNoStepDoneInOneProcessAndIsScheduledAlike) {
  std::map<uint64_t, std::vector<uint64_t>> received[2];
  uint64_t steps[2] = {0, 0};
  std::vector<int64_t> times[2];
  std::vector<uint64_t> dones[2];
  for (int fixed = 0; fixed < 2; ++fixed) {
    auto c = std::make_unique<Consumer>("c", kTopicP, 5 * kSec);
    Consumer* cp = c.get();
    std::vector<std::unique_ptr<Node>> nodes;
    auto plant = std::make_unique<Producer>("plant", "test/clock", 2 * kSec);
    Producer* pp = plant.get();
    nodes.push_back(std::move(plant));
    nodes.push_back(std::make_unique<Sampled>(fixed == 1));
    nodes.push_back(std::move(c));
    auto run = std::make_unique<::Run>();
    run->scenario = MakeScenario({Spec("plant", "plant"), Spec("s", "x"), Spec("c", "y")}, 20 * kSec);
    DoneCounter counter;
    auto reader = run->bus.CreateReader(std::string(topics::kStepDone) + "/s", MessageTraits<msg::StepDone>::Ops(),
                                        QosKind::kClock, &counter);
    run->host = std::make_unique<Host>(run->scenario, std::move(nodes), std::set<std::string>{"plant", "s", "c"},
                                       run->bus, HostOptions{"test", ""});
    ASSERT_EQ(run->host->Run(), 0) << run->host->abort_reason();
    received[fixed] = cp->received;
    steps[fixed] = run->host->steps();
    times[fixed] = pp->times;
    dones[fixed] = counter.steps;
  }
  EXPECT_EQ(received[1], received[0]);
  EXPECT_EQ(steps[1], steps[0]);
  EXPECT_EQ(times[1], times[0]);
  std::vector<int64_t> expected;   // s every 3 s, c every 5 s, the plant 2 s after each step
  for (int64_t t : {0, 2, 3, 5, 6, 8, 9, 10, 12, 14, 15, 17, 18, 20}) expected.push_back(t * kSec);
  EXPECT_EQ(times[0], expected);
  EXPECT_EQ(dones[0].size(), 7u);   // 0 3 6 9 12 15 18
  EXPECT_EQ(dones[1], std::vector<uint64_t>{});
}

// A node that declares a fixed interval and then asks for another fails, named, with both intervals.
TEST(Host, ANodeThatBreaksItsFixedIntervalFails) {
  auto s = std::make_unique<Sampled>(true);
  s->wobble = true;
  std::vector<std::unique_ptr<Node>> nodes;
  nodes.push_back(std::make_unique<Producer>("plant", "test/clock", kSec));
  nodes.push_back(std::move(s));
  nodes.push_back(std::make_unique<Consumer>("c", kTopicP, kSec));
  auto run = Execute(MakeScenario({Spec("plant", "plant"), Spec("s", "x"), Spec("c", "y")}, 10 * kSec), std::move(nodes));
  EXPECT_EQ(run->rc, 1);
  const std::string why = run->host->abort_reason();
  EXPECT_NE(why.find("node 's' failed at step 3"), std::string::npos) << why;
  EXPECT_NE(why.find("not t + 3000000000 ns as at its first step"), std::string::npos) << why;
}

// An external input (AcceptExternal: an operator's console) takes samples from outside the scenario,
// delivered at the node's next step; a plain input of the same node still drops them.
class Operator : public Node {
 public:
  Operator() : Node("c", 1) {
    console_ = &DeclareInput<msg::MagnetorquerActuation>("console", kTopicP, QosKind::kCommand);
    console_->AcceptExternal();
    plain_ = &DeclareInput<msg::MagnetorquerActuation>("plain", kTopicC);
  }
  int64_t Step(const StepContext& ctx) override {
    console_seen += console_->samples().size();
    plain_seen += plain_->samples().size();
    return ctx.t_ns + kSec;
  }
  size_t console_seen = 0, plain_seen = 0;

 private:
  Input<msg::MagnetorquerActuation>* console_;
  Input<msg::MagnetorquerActuation>* plain_;
};

TEST(Host, ExternalInputsTakeSamplesFromOutsideTheScenario) {
  Scenario sc = MakeScenario({Spec("plant", "plant"), Spec("c", "y")}, 2 * kSec);
  InProcessBus bus;
  std::vector<std::unique_ptr<Node>> nodes;
  nodes.push_back(std::make_unique<Producer>("plant", "test/clock", kSec));
  auto c = std::make_unique<Operator>();
  Operator* cp = c.get();
  nodes.push_back(std::move(c));
  Host host(sc, std::move(nodes), {"plant", "c"}, bus, HostOptions{"test", ""});
  auto console = bus.CreateWriter(kTopicP, MessageTraits<msg::MagnetorquerActuation>::Ops(), QosKind::kCommand);
  auto intruder = bus.CreateWriter(kTopicC, MessageTraits<msg::MagnetorquerActuation>::Ops(), QosKind::kData);
  msg::MagnetorquerActuation m;
  m.header().source_node("operator-console");
  console->Write(&m);
  console->Write(&m);
  intruder->Write(&m);
  EXPECT_EQ(host.Run(), 0) << host.abort_reason();
  EXPECT_EQ(cp->console_seen, 2u);
  EXPECT_EQ(cp->plain_seen, 0u);
}

// Paced mode's lateness figures (docs/runtime.md): nearest-rank percentiles of known values, in the 1 µs
// histogram (below 50 ms) and beyond it (exact).
TEST(Pacing, LatenessPercentilesByNearestRank) {
  PacingRecord p;
  EXPECT_EQ(p.Summary()["steps"], 0);
  EXPECT_FALSE(p.Summary().contains("lateness_p50_ms"));
  for (int i = 100; i >= 1; --i) p.Add(i * 1e-3 - 0.5e-6);   // 0.9995 .. 99.9995 ms, in any order
  const auto s = p.Summary();
  EXPECT_EQ(s["steps"], 100);
  EXPECT_NEAR(s["lateness_p50_ms"].get<double>(), 50.0, 1e-9);   // 49.9995 ms: its 1 µs bin's upper edge
  // beyond 50 ms: exact
  EXPECT_NEAR(s["lateness_p99_ms"].get<double>(), 99.0 - 0.0005, 1e-9);
  EXPECT_NEAR(s["lateness_max_ms"].get<double>(), 100.0 - 0.0005, 1e-9);
  EXPECT_EQ(s["late_over_1ms"], 99);   // 0.9995 ms is not over
  PacingRecord q;   // below 50 ms: to the microsecond, never below the value
  for (int i = 0; i < 1000; ++i) q.Add(i < 980 ? 0.3004e-3 : 2.5e-3);
  EXPECT_NEAR(q.Summary()["lateness_p50_ms"].get<double>(), 0.301, 1e-9);
  EXPECT_NEAR(q.Summary()["lateness_p99_ms"].get<double>(), 2.5, 1e-9);   // (a bin edge above the max: the max)
  EXPECT_NEAR(q.Summary()["lateness_max_ms"].get<double>(), 2.5, 1e-9);
  EXPECT_EQ(q.Summary()["late_over_1ms"], 20);
}
