// The host's private parts, shared by its sources (host.cc: the node runner and the run; host_startup.cc:
// construction, endpoints, discovery and readiness; host_clock.cc: the lockstep clock's step; host_control.cc:
// the control plane's sinks and who may speak in a run). Not a public header.
#pragma once

#include "satsim/runtime/host.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <thread>

#include "satsim/runtime/files.h"
#include "satsim/runtime/log.h"
#include "satsim/runtime/topics.h"

namespace satsim::runtime {
namespace host_detail {

// A wait of the step protocol in slices, so that a stop request (SIGTERM) is seen within 100 ms.
template <class Lock, class TimePoint>
void WaitSlice(std::condition_variable& cv, Lock& lock, TimePoint deadline) {
  const auto slice_end = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
  if (deadline < slice_end) cv.wait_until(lock, deadline);
  else cv.wait_until(lock, slice_end);
}

// Sets a node's cumulative per-topic counts from a StepDone's (or StepBegin's) list, without a string made per
// topic and step (the names are known after the first).
template <class Counts, class List>
void UpdateCounts(Counts& counts, const List& written) {
  for (const auto& c : written) {
    const std::string_view topic(c.topic().c_str(), c.topic().size());
    auto it = counts.find(topic);
    if (it == counts.end()) counts.emplace(std::string(topic), c.count());
    else it->second = c.count();
  }
}

// Logs a message from a node that the scenario does not know, once per name and place.
void ReportUnknownSource(const std::string& source, const std::string& where, const std::string& file);

}  // namespace host_detail

struct Host::Entry {
  std::string name;
  std::string process;
  int order = 0;
  bool lookahead = false;
  LossPolicy on_loss = LossPolicy::kHalt;
  bool local = false;
  bool external = false;         // run by a program satsim did not start (docs/hardware.md)
  uint16_t spacecraft = 0;       // a fleet's spacecraft node: its id (it reads only that spacecraft's); 0: any
  std::string spacecraft_name;   // ("" unless a fleet's spacecraft node)
  int64_t own_next_ns = 0;       // (local nodes) the next time the node asked for at its last step
  Node* node = nullptr;          // (local nodes only)
  NodeDeclaration declaration;   // its ports as wired, every_step: known for every node
  std::vector<std::string> input_topics;
  BusWriter* done_writer = nullptr;   // (local nodes) its process's StepDone writer for its spacecraft
  // Lockstep: its consumers count its samples and the clock knows its next time (a fixed interval), so after its
  // first step it writes a StepDone only to fail or to say it is alive (docs/runtime.md "Completion implied by the
  // data"). Known to every host alike (ImpliedCompletion).
  bool implied = false;
  // (Local fixed-interval nodes) what it asked for at its first step: t + interval_ns, or kNever at every step.
  bool interval_known = false;
  int64_t interval_ns = 0;
  // (Local implied nodes) its last step done, for a liveness StepDone (with own_next_ns), and when its last StepDone
  // was written.
  uint64_t last_step = 0;
  int64_t last_t_ns = 0;
  std::chrono::steady_clock::time_point last_done_sent{};
};

// How often a waiting host says that its implied nodes are alive (Host::SendLiveness).
inline constexpr std::chrono::milliseconds kLiveness{250};

struct Host::DoneState {
  int64_t last_step = -1;                 // latest StepDone received (steps arrive in order)
  std::map<std::string, uint64_t, std::less<>> counts; // its cumulative per-topic counts
  int64_t next_time_ns = 0;
  bool ready = false;
  bool failed = false;
  bool lost = false;
  std::string detail;
  int64_t last_active = -1;               // the two latest steps at which the node was active
  int64_t prev_active = -1;
  uint64_t active_count = 0;              // steps at which it was active so far (incl. last_active)
  bool interval_known = false;            // (implied nodes) its interval, learnt from its first StepDone
  int64_t interval_ns = 0;                // (kNever: it asks for no time)
  Clock::time_point last_heard = Clock::now();
};

// Received clock messages, shared with the bus's delivery threads (guarded by the bus mutex).
class Host::BeginSink final : public SampleSink {
 public:
  BeginSink(Bus& bus, Host& host) : bus_(bus), host_(host) {}
  void OnSample(const void* s) override { OnSampleFrom(s, WriterId{}); }
  void OnSampleFrom(const void* s, const WriterId& writer) override;
  std::deque<msg::StepBegin> queue;

 private:
  uint64_t next_step_ = 0;
  bool ended_ = false;
  Bus& bus_;
  Host& host_;
};

class Host::DoneSink final : public SampleSink {
 public:
  DoneSink(Bus& bus, Host& host) : bus_(bus), host_(host) {}
  void OnSample(const void* s) override { OnSampleFrom(s, WriterId{}); }
  void OnSampleFrom(const void* s, const WriterId& writer) override {
    const auto& d = *static_cast<const msg::StepDone*>(s);
    std::lock_guard<std::mutex> lock(bus_.mutex());
    const std::string source = d.header().source_node().to_string();
    auto it = states.find(source);
    if (it == states.end()) {
      host_.RefuseForeign(topics::kStepDone, writer, "a StepDone of '" + source + "', a node the scenario does not have");
      return;
    }
    DoneState& st = it->second;
    // Only the node's own process speaks for it; the clock too when it declares the node lost.
    const std::string& process = host_.entries_[host_.IndexOf(source)].process;
    std::string why;
    if (!host_.WriterIsProcess(writer, process, &why) &&
        !(d.state() == msg::NODE_LOST && host_.WriterIsProcess(writer, host_.clock_process_, nullptr))) {
      host_.RefuseForeign(topics::kStepDone, writer, "a StepDone of node '" + source + "' from " + why);
      return;
    }
    const Entry& entry = host_.entries_[host_.IndexOf(source)];
    // (An implied node's liveness StepDone repeats the step it last said it had done.)
    const bool liveness = entry.implied && st.interval_known && d.state() == msg::NODE_OK &&
                          static_cast<int64_t>(d.header().step()) == st.last_step;
    if ((d.state() == msg::NODE_OK || d.state() == msg::NODE_FAILED) && st.last_step >= 0 && !liveness &&
        static_cast<int64_t>(d.header().step()) <= st.last_step) {
      host_.RefuseForeign(topics::kStepDone, writer, "a StepDone of node '" + source + "' for step " +
                                                         std::to_string(d.header().step()) + ", already done");
      return;
    }
    st.last_heard = Clock::now();
    switch (d.state()) {
      case msg::NODE_READY:
        st.ready = true;
        return;
      case msg::NODE_LOST:
        st.lost = true;
        st.detail = d.detail();
        return;
      case msg::NODE_FAILED:
        st.failed = true;
        st.detail = d.detail();
        break;
      case msg::NODE_OK:
        break;
    }
    st.last_step = static_cast<int64_t>(d.header().step());
    if (entry.implied && st.interval_known) {
      // A liveness StepDone: the clock keeps the node's next time itself (ClockFinishStep).
    } else {
      st.next_time_ns = d.next_time_ns();
      if (entry.implied && d.state() == msg::NODE_OK) {
        st.interval_known = true;
        st.interval_ns = d.next_time_ns() == kNever ? kNever : d.next_time_ns() - d.header().sim_time_ns();
      }
    }
    host_detail::UpdateCounts(st.counts, d.written());
  }
  std::map<std::string, DoneState> states;

 private:
  Bus& bus_;
  Host& host_;
};


// The recorders' READY: the clock starts the run only when every recorder has matched all its readers
// (they are volatile: what is written before they match is lost to them).
class Host::RecorderReadySink final : public SampleSink {
 public:
  explicit RecorderReadySink(Bus& bus) : bus_(bus) {}
  void OnSample(const void* s) override {
    const auto& d = *static_cast<const msg::StepDone*>(s);
    std::lock_guard<std::mutex> lock(bus_.mutex());
    if (d.state() == msg::NODE_READY) ready.insert(d.header().source_node().to_string() + "#" + d.detail().to_string());
  }
  std::set<std::string> ready;   // caller holds the bus mutex

 private:
  Bus& bus_;
};

// One reader per topic and process; fans samples out to every local input of that topic. A sample signed
// with a node of the scenario must come from that node's process (a replay or another run's process in this
// run's partition writes with the same node names): otherwise it is refused and counted.
class Host::FanOut final : public SampleSink {
 public:
  FanOut(Host& host, std::string topic) : host_(host), topic_(std::move(topic)) {}
  void OnSample(const void* s) override {
    for (InputBase* in : inputs) in->OnSample(s);
  }
  void OnSampleFrom(const void* s, const WriterId& writer) override {
    if (writer.known() && !Admitted(s, writer)) return;
    OnSample(s);
  }
  std::vector<InputBase*> inputs;

 private:
  // Whether the writer may write for the sample's source node. The answer per writer and source is kept
  // (a writer's participant does not change): one look-up per writer, not per sample.
  bool Admitted(const void* s, const WriterId& writer) {
    const SampleHeader h = inputs.front()->ops().header(s);
    // (A topic's reader and the frames may both deliver here: an input that accepts external samples on a framed
    // topic, ExternalOnly.)
    std::lock_guard<std::mutex> cache_lock(cache_mutex_);
    auto it = cache_.find(writer.guid);
    if (it != cache_.end() && it->second.first == h.source_node) {
      if (!it->second.second) {
        std::lock_guard<std::mutex> lock(host_.bus_.mutex());
        host_.RefuseForeign(topic_, writer, "");   // counted; logged the first time
      }
      return it->second.second;
    }
    const int p = host_.IndexOf(h.source_node);
    bool ok = true;
    std::string why;
    // (A source the scenario does not know is the inputs' to judge: dropped and logged, or an external input.)
    if (p >= 0) ok = host_.WriterIsProcess(writer, host_.entries_[p].process, &why);
    if (!ok) {
      std::lock_guard<std::mutex> lock(host_.bus_.mutex());
      host_.RefuseForeign(topic_, writer, "a sample of node '" + h.source_node + "' from " + why);
    }
    cache_[writer.guid] = {h.source_node, ok};
    return ok;
  }
  Host& host_;
  std::string topic_;
  std::mutex cache_mutex_;
  std::map<std::array<uint8_t, 16>, std::pair<std::string, bool>> cache_;
};

// (Frames) the topic reader of an input that takes samples from outside the scenario: only those pass to the input,
// since the run's own processes' samples of the topic reach it in frames (their writers also write on the topic
// while such a reader is matched, and would be delivered twice).
class Host::ExternalOnly final : public SampleSink {
 public:
  ExternalOnly(Host& host, FanOut& fan) : host_(host), fan_(fan) {}
  void OnSample(const void* s) override { fan_.OnSample(s); }
  void OnSampleFrom(const void* s, const WriterId& writer) override {
    ParticipantClaim c;
    if (writer.known() && host_.bus_.WriterClaim(writer, &c) && c.satsim && !c.process.empty()) return;
    fan_.OnSampleFrom(s, writer);
  }

 private:
  Host& host_;
  FanOut& fan_;
};


}  // namespace satsim::runtime
