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

namespace fs = std::filesystem;

namespace {
std::atomic<int> g_stop_signal{0};

// A wait of the step protocol in slices, so that a stop request (SIGTERM) is seen within 100 ms.
template <class Lock, class TimePoint>
void WaitSlice(std::condition_variable& cv, Lock& lock, TimePoint deadline) {
  const auto slice_end = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
  if (deadline < slice_end) cv.wait_until(lock, deadline);
  else cv.wait_until(lock, slice_end);
}

// Logs a message from a node that the scenario does not know, once per name and place.
void ReportUnknownSource(const std::string& source, const std::string& where, const std::string& file) {
  static std::mutex mutex;
  static std::set<std::string> seen;
  std::lock_guard<std::mutex> lock(mutex);
  if (seen.insert(where + "|" + source).second) {
    spdlog::error("{}: message from unknown node '{}' (not in scenario {}): dropped", where, source, file);
  }
}
}  // namespace

void RequestStop(int signal_number) { g_stop_signal.store(signal_number); }
int StopRequested() { return g_stop_signal.load(); }

bool LingerRequested() {
  const char* v = std::getenv("SATSIM_LINGER");
  return v && *v && ParseIntEnv("SATSIM_LINGER", v, 0, 1) == 1;
}

void LingerUntilStopped() {
  if (!LingerRequested() || StopRequested()) return;
  spdlog::info("finished; lingering until stopped (SATSIM_LINGER=1)");
  while (!StopRequested()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
}

std::string Host::StopReason() const {
  const int sig = StopRequested();
  return std::string("stopped by signal ") + std::to_string(sig) + " (" + strsignal(sig) + ") at step " +
         std::to_string(steps_ > 0 ? steps_ - 1 : 0);
}

struct Host::Entry {
  std::string name;
  std::string process;
  int order = 0;
  bool lookahead = false;
  LossPolicy on_loss = LossPolicy::kHalt;
  bool local = false;
  Node* node = nullptr;
};

struct Host::DoneState {
  int64_t last_step = -1;                 // latest StepDone received (steps arrive in order)
  std::map<std::string, uint64_t> counts; // its cumulative per-topic counts
  int64_t next_time_ns = 0;
  bool ready = false;
  bool failed = false;
  bool lost = false;
  std::string detail;
  int64_t last_active = -1;               // the two latest steps at which the node was active
  int64_t prev_active = -1;
  uint64_t active_count = 0;              // steps at which it was active so far (incl. last_active)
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
    if ((d.state() == msg::NODE_OK || d.state() == msg::NODE_FAILED) && st.last_step >= 0 &&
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
    st.next_time_ns = d.next_time_ns();
    for (const auto& c : d.written()) st.counts[c.topic().to_string()] = c.count();
  }
  std::map<std::string, DoneState> states;

 private:
  Bus& bus_;
  Host& host_;
};

// A step announcement also carries the clock node's StepDone for that step. Accepted only from the clock's
// process and only for the step due next (each step once; nothing after the run's end).
void Host::BeginSink::OnSampleFrom(const void* s, const WriterId& writer) {
  const auto& sb = *static_cast<const msg::StepBegin*>(s);
  std::lock_guard<std::mutex> lock(bus_.mutex());
  std::string why;
  if (host_.clock_name_ != sb.header().source_node().c_str()) {
    why = "a StepBegin signed '" + sb.header().source_node().to_string() + "', not the clock '" + host_.clock_name_ + "'";
  } else if (!host_.WriterIsProcess(writer, host_.clock_process_, &why)) {
    why = "a StepBegin from " + why;
  } else if (ended_) {
    why = "a StepBegin after the run's end";
  } else if (sb.header().step() != next_step_) {
    why = "a StepBegin of step " + std::to_string(sb.header().step()) + " where step " + std::to_string(next_step_) +
          " was due";
  }
  if (!why.empty()) {
    host_.RefuseForeign(topics::kStepBegin, writer, why);
    return;
  }
  next_step_ = sb.header().step() + 1;
  ended_ = sb.state() != msg::RUN_RUNNING;
  queue.push_back(sb);
  if (sb.state() != msg::RUN_RUNNING) return;
  DoneState& st = host_.done_sink_->states[host_.clock_name_];
  st.last_heard = Clock::now();
  st.last_step = static_cast<int64_t>(sb.header().step());
  st.next_time_ns = sb.clock_next_time_ns();
  for (const auto& c : sb.clock_written()) st.counts[c.topic().to_string()] = c.count();
}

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
  std::map<std::array<uint8_t, 16>, std::pair<std::string, bool>> cache_;   // (DDS delivers one sample at a time per reader)
};

Host::Host(const Scenario& scenario, std::vector<std::unique_ptr<Node>> nodes, const std::set<std::string>& local,
           Bus& bus, const HostOptions& options)
    : scenario_(scenario), bus_(bus), options_(options), nodes_(std::move(nodes)) {
  paced_ = scenario.mode == TimeMode::kPaced;
  begin_sink_ = std::make_unique<BeginSink>(bus_, *this);
  clock_name_ = scenario.ClockNode().name;
  clock_process_ = scenario.ClockNode().process;
  done_sink_ = std::make_unique<DoneSink>(bus_, *this);
  for (size_t i = 0; i < nodes_.size(); ++i) {
    const NodeSpec* spec = scenario.FindNode(nodes_[i]->name());
    if (!spec) throw std::invalid_argument("node '" + nodes_[i]->name() + "' is not in the scenario");
    Entry e;
    e.name = spec->name;
    e.process = spec->process;
    e.order = static_cast<int>(i);
    e.lookahead = spec->lookahead;
    e.on_loss = spec->on_loss;
    e.local = local.count(e.name) > 0;
    e.node = nodes_[i].get();
    if (e.local && spec->name == clock_name_) is_clock_ = true;
    index_[e.name] = e.order;
    entries_.push_back(e);
    done_sink_->states[e.name];
    reports_[e.name];
    for (const auto& out : nodes_[i]->outputs()) {
      producers_[out->topic()].push_back(e.order);
      if (out->rate() == OutputRate::kEveryStep) every_step_.insert({e.order, out->topic()});
    }
    for (const auto& in : nodes_[i]->inputs()) consumer_processes_[in->topic()].insert(e.process);
  }
  for (const auto& e : entries_) {
    for (const auto& in : e.node->inputs()) {
      for (int p : producers_[in->topic()]) {
        if (p == e.order) throw std::invalid_argument("node '" + e.name + "' reads its own output " + in->topic());
      }
    }
  }
  CreateEndpoints();
}

Host::~Host() = default;

bool Host::WriterIsProcess(const WriterId& w, const std::string& process, std::string* why) const {
  if (!w.known()) return true;   // the in-process bus: every writer is the run's
  // The participants already found to be of the run, by GUID prefix (a participant's claim does not change):
  // one look-up in the bus's table per participant, not per sample.
  std::array<uint8_t, 12> prefix;
  std::copy(w.guid.begin(), w.guid.begin() + 12, prefix.begin());
  {
    std::lock_guard<std::mutex> lock(claims_mutex_);
    auto it = known_processes_.find(prefix);
    if (it != known_processes_.end() && it->second == process) return true;
  }
  ParticipantClaim c;
  std::string what;
  if (!bus_.WriterClaim(w, &c)) what = "an undiscovered participant";
  else if (!c.satsim) what = "a participant that is not satsim's";
  else if (c.process != process) what = c.process.empty() ? "a tool's participant" : "process '" + c.process + "'";
  else {
    std::lock_guard<std::mutex> lock(claims_mutex_);
    known_processes_[prefix] = c.process;
    return true;
  }
  if (why) *why = what + " (" + bus_.DescribeWriter(w) + ")";
  return false;
}

void Host::RefuseForeign(const std::string& topic, const WriterId& w, const std::string& why) {
  std::string key(w.guid.begin(), w.guid.end());
  key += topic;
  Refused& r = refused_[key];
  ++refused_total_;
  if (r.count++ == 0) {
    r.writer = bus_.DescribeWriter(w) + " on " + topic;
    r.why = why;
    spdlog::warn("refused a sample on {}: {}; further ones from this writer are counted, not logged",
                 topic, why);
  }
}

uint64_t Host::refused_foreign_samples() const {
  std::lock_guard<std::mutex> lock(bus_.mutex());
  return refused_total_;
}

std::string Host::DisturbanceNote() const {
  if (refused_.empty()) return "";
  std::string note;
  for (const auto& [k, r] : refused_) {
    note += (note.empty() ? "" : "; ") + r.writer + ": " + std::to_string(r.count) + " sample(s) refused (first: " +
            r.why + ")";
  }
  return note;
}

std::string Host::Blame(const std::string& reason) const {
  std::lock_guard<std::mutex> lock(bus_.mutex());
  return BlameLocked(reason);
}

std::string Host::BlameLocked(const std::string& reason) const {
  const std::string note = DisturbanceNote();
  if (note.empty()) return reason;
  return "the run was disturbed by writers outside it: " + note + "; then: " + reason;
}

bool Host::EveryStep(int producer, const std::string& topic) const {
  return every_step_.count({producer, topic}) > 0;
}

int Host::IndexOf(const std::string& name) const {
  auto it = index_.find(name);
  return it == index_.end() ? -1 : it->second;
}

std::string Host::Describe(const std::string& node) const {
  const int i = IndexOf(node);
  return i < 0 ? "'" + node + "'" : "'" + node + "' (process " + entries_[i].process + ")";
}

std::string Host::DoneTopic(const std::string& process) { return std::string(topics::kStepDone) + "/" + process; }

// Whether a process needs the StepDone messages of another: the clock needs everyone's, everyone
// needs the clock process's (its other nodes, and LOST notices), and a consumer needs its producers'.
bool Host::NeedsDonesOf(const std::string& reader_process, const std::string& writer_process) const {
  if (reader_process == clock_process_ || writer_process == clock_process_) return true;
  for (const auto& c : entries_) {
    if (c.process != reader_process) continue;
    for (const auto& in : c.node->inputs()) {
      auto it = producers_.find(in->topic());
      if (it == producers_.end()) continue;
      for (int p : it->second) {
        if (entries_[p].process == writer_process && !EveryStep(p, in->topic())) return true;
      }
    }
  }
  return false;
}

void Host::CreateEndpoints() {
  const std::vector<std::string> processes = scenario_.Processes();
  std::set<std::string> local_processes;
  for (const auto& e : entries_) {
    if (e.local) local_processes.insert(e.process);
  }
  // Clock topics: the clock writes step_begin, every process reads it; each process writes its own
  // step_done topic, read by the processes that need it (NeedsDonesOf).
  readers_.push_back({bus_.CreateReader(topics::kStepBegin, MessageTraits<msg::StepBegin>::Ops(), QosKind::kClock,
                                       begin_sink_.get()),
                      1, topics::kStepBegin});
  if (is_clock_) {
    auto w = bus_.CreateWriter(topics::kStepBegin, MessageTraits<msg::StepBegin>::Ops(), QosKind::kClock);
    begin_writer_ = w.get();
    expected_writers_.push_back({std::move(w), static_cast<int>(processes.size()), topics::kStepBegin});
  }
  if (is_clock_ && options_.recorders > 0) {
    recorder_ready_sink_ = std::make_unique<RecorderReadySink>(bus_);
    readers_.push_back({bus_.CreateReader(topics::kRecorderReady, MessageTraits<msg::StepDone>::Ops(), QosKind::kClock,
                                         recorder_ready_sink_.get()),
                        options_.recorders, topics::kRecorderReady});
  }
  std::set<std::string> done_topics_read;
  for (const auto& mine : local_processes) {
    int readers = 0;
    for (const auto& other : processes) readers += NeedsDonesOf(other, mine) ? 1 : 0;
    auto w = bus_.CreateWriter(DoneTopic(mine), MessageTraits<msg::StepDone>::Ops(), QosKind::kClock);
    done_writers_[mine] = w.get();
    expected_writers_.push_back({std::move(w), readers, DoneTopic(mine)});
    for (const auto& other : processes) {
      if (!NeedsDonesOf(mine, other) || !done_topics_read.insert(other).second) continue;
      readers_.push_back({bus_.CreateReader(DoneTopic(other), MessageTraits<msg::StepDone>::Ops(), QosKind::kClock,
                                           done_sink_.get()),
                          1, DoneTopic(other)});
    }
  }
  std::map<std::string, FanOut*> fan_by_topic;
  for (auto& e : entries_) {
    if (!e.local) continue;
    for (const auto& out : e.node->outputs()) {
      auto w = bus_.CreateWriter(out->topic(), out->ops(), out->qos());
      out->Attach(w.get());
      expected_writers_.push_back({std::move(w), static_cast<int>(consumer_processes_[out->topic()].size()), out->topic()});
    }
    for (const auto& in : e.node->inputs()) {
      FanOut*& fan = fan_by_topic[in->topic()];
      if (!fan) {
        fanouts_.push_back(std::make_unique<FanOut>(*this, in->topic()));
        fan = fanouts_.back().get();
        auto r = bus_.CreateReader(in->topic(), in->ops(), in->qos(), fan);
        readers_.push_back({std::move(r), static_cast<int>(producers_[in->topic()].size()), in->topic()});
      }
      fan->inputs.push_back(in.get());
    }
  }
}

bool Host::WaitMatched() {
  // A recorder (satsim-record) reads every topic: wait for it too, so that it misses nothing. (A tapped
  // bus's recorder reads the tap instead; its READY says it has matched every process's tap.)
  if (options_.recorders > 0 && !recorders_added_ && !bus_.tapped()) {
    for (auto& s : expected_writers_) s.expected += options_.recorders;
    recorders_added_ = true;
  }
  const auto deadline = Clock::now() + std::chrono::duration<double>(std::max(20.0, 4 * scenario_.node_timeout_s));
  auto next_report = Clock::now() + std::chrono::seconds(5);
  // Matched counts come from DDS: never ask for them while holding the bus mutex, which DDS
  // listener threads take inside their callbacks (lock-order inversion otherwise). Poll instead.
  while (true) {
    std::string missing;
    for (const auto& s : expected_writers_) {
      if (s.w->matched() < s.expected) {
        missing += " writer " + s.topic + " (" + std::to_string(s.w->matched()) + "/" + std::to_string(s.expected) + ")";
      }
    }
    for (const auto& s : readers_) {
      if (s.r->matched() < s.expected) {
        missing += " reader " + s.topic + " (" + std::to_string(s.r->matched()) + "/" + std::to_string(s.expected) + ")";
      }
    }
    if (missing.empty()) return true;
    if (StopRequested()) {
      abort_reason_ = StopReason() + ", during discovery";
      return false;
    }
    if (Clock::now() > next_report) {
      spdlog::info("still waiting for discovery:{}", missing);
      next_report = Clock::now() + std::chrono::seconds(5);
    }
    if (Clock::now() > deadline) {
      abort_reason_ = Blame("DDS discovery did not complete: unmatched endpoints" + missing +
                            " (is every process of the scenario running, on the same domain and run?)");
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

bool Host::WaitReady() {
  const auto deadline = Clock::now() + std::chrono::duration<double>(std::max(20.0, 4 * scenario_.node_timeout_s));
  std::unique_lock<std::mutex> lock(bus_.mutex());
  while (true) {
    std::string missing;
    for (const auto& e : entries_) {
      if (!done_sink_->states[e.name].ready) missing += (missing.empty() ? "" : ", ") + Describe(e.name);
    }
    if (recorder_ready_sink_ && static_cast<int>(recorder_ready_sink_->ready.size()) < options_.recorders) {
      missing += std::string(missing.empty() ? "" : ", ") + "the recorder (satsim-record: its readers are not all matched)";
    }
    if (missing.empty()) return true;
    if (StopRequested()) {
      abort_reason_ = StopReason() + ", before the run started";
      return false;
    }
    if (Clock::now() > deadline) {
      abort_reason_ = BlameLocked("start-up: no ready signal from " + missing);
      return false;
    }
    bus_.cv().wait_for(lock, std::chrono::milliseconds(50));
  }
}

bool Host::WaitBegin(uint64_t k, msg::StepBegin& out) {
  const double timeout_s = (k == 0 ? std::max(20.0, 4 * scenario_.node_timeout_s) : 2 * scenario_.node_timeout_s);
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  std::unique_lock<std::mutex> lock(bus_.mutex());
  while (true) {
    auto& q = begin_sink_->queue;
    while (!q.empty() && q.front().header().step() < k && q.front().state() == msg::RUN_RUNNING) q.pop_front();
    if (!q.empty()) {
      out = q.front();
      q.pop_front();
      return true;
    }
    if (Clock::now() > deadline || StopRequested()) return false;
    WaitSlice(bus_.cv(), lock, deadline);
  }
}

int64_t Host::RequiredStep(int p, int c, uint64_t k) const {
  const DoneState& st = done_sink_->states.at(entries_[p].name);
  if (st.lost) return -1;
  const bool same_step = p < c && !entries_[p].lookahead;
  if (same_step) return st.last_active;
  return st.last_active == static_cast<int64_t>(k) ? st.prev_active : st.last_active;
}

// Caller holds the bus mutex.
bool Host::InputsComplete(const Entry& e, uint64_t k, std::string* missing) const {
  bool complete = true;
  for (const auto& in : e.node->inputs()) {
    auto it = producers_.find(in->topic());
    if (it == producers_.end()) continue;
    for (int p : it->second) {
      const int64_t j = RequiredStep(p, e.order, k);
      if (j < 0) continue;
      const DoneState& st = done_sink_->states.at(entries_[p].name);
      bool ok;
      if (EveryStep(p, in->topic())) {
        // One sample per active step: the count is known without the producer's StepDone.
        const uint64_t expected = st.active_count - (j == st.last_active ? 0 : 1);
        ok = in->received_from(entries_[p].name) >= expected;
      } else {
        ok = st.last_step >= j;
        if (ok) {
          auto c = st.counts.find(in->topic());
          ok = c == st.counts.end() || in->received_from(entries_[p].name) >= c->second;
        }
      }
      if (!ok) {
        complete = false;
        if (missing) *missing += (missing->empty() ? "" : ", ") + entries_[p].name + " (" + in->topic() + ")";
      }
    }
  }
  return complete;
}

bool Host::RunNode(Entry& e, uint64_t k, int64_t t_ns, int64_t prev_t_ns, bool publish_done, int64_t* next_out) {
  if (!paced_) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(scenario_.node_timeout_s * 2);
    std::unique_lock<std::mutex> lock(bus_.mutex());
    std::string missing;
    while (!InputsComplete(e, k, nullptr)) {
      if (Clock::now() > deadline) {
        InputsComplete(e, k, &missing);
        abort_reason_ = BlameLocked("node '" + e.name + "' waited " + std::to_string(scenario_.node_timeout_s * 2) +
                                    " s for inputs of step " + std::to_string(k) + " from: " + missing);
        return false;
      }
      if (StopRequested()) {
        abort_reason_ = StopReason();
        return false;
      }
      WaitSlice(bus_.cv(), lock, deadline);
    }
  }
  const int c = e.order;
  const auto eligible = [&](const std::string& source, uint64_t step) {
    const int p = IndexOf(source);
    if (p < 0) {
      ReportUnknownSource(source, "node '" + e.name + "'", scenario_.file);
      return InputBase::kDrop;
    }
    if (paced_) return InputBase::kDeliver;
    const bool now = step < k || (step == k && p < c && !entries_[p].lookahead);
    return now ? InputBase::kDeliver : InputBase::kKeep;
  };
  // An external input: samples from outside the scenario are delivered at this step (not logged as unknown).
  const auto eligible_external = [&](const std::string& source, uint64_t step) {
    return IndexOf(source) >= 0 ? eligible(source, step) : InputBase::kDeliver;
  };
  const InputBase::Eligible eligible_fn = eligible, eligible_external_fn = eligible_external;
  const auto order = [&](const std::string& source) { return IndexOf(source); };
  for (const auto& in : e.node->inputs()) in->Release(in->external() ? eligible_external_fn : eligible_fn, order);

  StepContext ctx;
  ctx.t_ns = t_ns;
  ctx.step = k;
  ctx.prev_t_ns = prev_t_ns;
  e.node->SetContext(ctx);
  SetLogSimTime(ctx.t_ns, k);
  int64_t next = kNever;
  NodeReport& report = reports_[e.name];
  try {
    std::vector<uint64_t> before;
    for (const auto& out : e.node->outputs()) before.push_back(out->written());
    next = e.node->Step(ctx);
    if (next <= ctx.t_ns) {
      throw std::logic_error("asked for next time " + std::to_string(next) + " ns, not after the present step");
    }
    for (size_t i = 0; i < e.node->outputs().size(); ++i) {
      const auto& out = e.node->outputs()[i];
      if (out->rate() == OutputRate::kEveryStep && out->written() != before[i] + 1) {
        throw std::logic_error("output '" + out->port() + "' is declared one sample per step but " +
                               std::to_string(out->written() - before[i]) + " were written");
      }
    }
  } catch (const std::exception& ex) {
    const std::string detail = std::string("node '") + e.name + "' failed at step " + std::to_string(k) + ": " +
                               ex.what();
    spdlog::error("{}", detail);
    report.status = "failed";
    report.detail = detail;
    if (publish_done) PublishDone(e.name, k, ctx.t_ns, kNever, msg::NODE_FAILED, detail, &e);
    else abort_reason_ = detail;
    return false;
  }
  ++report.steps;
  if (next_out) *next_out = next;
  if (publish_done) PublishDone(e.name, k, ctx.t_ns, next, msg::NODE_OK, "", &e);
  return true;
}

bool Host::ClockBeginStep(uint64_t k, int64_t t_ns, int64_t prev_t_ns, const std::vector<std::string>& active) {
  Entry& clock = entries_[IndexOf(clock_name_)];
  int64_t next = kNever;
  if (!RunNode(clock, k, t_ns, prev_t_ns, false, &next)) {
    PublishBegin(k, t_ns, prev_t_ns, msg::RUN_ABORTED, {}, abort_reason_);
    return false;
  }
  PublishBegin(k, t_ns, prev_t_ns, msg::RUN_RUNNING, active, "", &clock, next);
  return true;
}

// The cumulative per-topic counts of a node's outputs, as StepDone carries them.
static std::vector<msg::TopicCount> OutputCounts(const Node& node) {
  std::vector<msg::TopicCount> counts;
  for (const auto& out : node.outputs()) {
    msg::TopicCount c;
    c.topic(out->topic());
    c.count(out->written());
    counts.push_back(c);
  }
  return counts;
}

void Host::PublishBegin(uint64_t k, int64_t t_ns, int64_t prev_t_ns, int state,
                        const std::vector<std::string>& active, const std::string& reason, const Entry* clock_entry,
                        int64_t clock_next) {
  msg::StepBegin sb;
  sb.spacecraft_id(0);
  sb.header().sim_time_ns(t_ns);
  sb.header().step(k);
  sb.header().source_node(scenario_.ClockNode().name);
  sb.prev_time_ns(prev_t_ns);
  sb.state(static_cast<msg::RunState>(state));
  for (const auto& a : active) sb.active_nodes().push_back(a);
  sb.reason(reason.substr(0, 255));
  sb.clock_next_time_ns(clock_next);
  if (clock_entry) sb.clock_written(OutputCounts(*clock_entry->node));
  begin_writer_->Write(&sb);
}

void Host::PublishDone(const std::string& node, uint64_t k, int64_t t_ns, int64_t next, int state,
                       const std::string& detail, const Entry* e) {
  msg::StepDone d;
  d.spacecraft_id(0);
  d.header().sim_time_ns(t_ns);
  d.header().step(k);
  d.header().source_node(node);
  d.next_time_ns(next);
  d.state(static_cast<msg::NodeState>(state));
  d.detail(detail.substr(0, 255));
  if (e) d.written(OutputCounts(*e->node));
  const Entry* owner = e ? e : &entries_[IndexOf(node)];
  done_writers_.at(e ? owner->process : clock_process_)->Write(&d);
}

void Host::WriteProgress(int64_t t_ns, uint64_t k, bool force) {
  if (options_.out_dir.empty()) return;
  const auto now = Clock::now();
  if (!force && now - last_progress_ < std::chrono::milliseconds(250)) return;
  last_progress_ = now;
  // (Progress is for the person watching: a failure to write it is not the run's.)
  try {
    WriteFileAtomically(options_.out_dir + "/progress",
                        std::to_string(t_ns) + " " + std::to_string(scenario_.duration_ns) + " " + std::to_string(k) + "\n",
                        false);
  } catch (const IoError& e) {
    if (!progress_failed_) spdlog::warn("progress not written: {}", e.what());
    progress_failed_ = true;
  }
}

// The clock's end of step k: wait for every active node, then announce k+1 (or the end).
// Returns -1 to go on, or an exit code.
int Host::ClockFinishStep(const msg::StepBegin& sb) {
  const uint64_t k = sb.header().step();
  const int64_t t_k = sb.header().sim_time_ns();
  std::set<std::string> active;
  for (const auto& a : sb.active_nodes()) active.insert(a.to_string());
  std::unique_lock<std::mutex> lock(bus_.mutex());
  auto& states = done_sink_->states;
  if (!paced_) {
    auto deadline = Clock::now() + std::chrono::duration<double>(scenario_.node_timeout_s);
    while (true) {
      std::vector<int> missing;
      bool any_failed = false;
      for (const auto& e : entries_) any_failed |= states[e.name].failed;
      if (any_failed) break;   // no point waiting: the run aborts below
      for (const auto& e : entries_) {
        const DoneState& st = states[e.name];
        if (active.count(e.name) && !st.lost && !st.failed && st.last_step < static_cast<int64_t>(k)) {
          missing.push_back(e.order);
        }
      }
      if (missing.empty()) break;
      if (StopRequested()) {
        abort_reason_ = StopReason();
        lock.unlock();
        PublishBegin(k + 1, t_k, t_k, msg::RUN_ABORTED, {}, abort_reason_);
        return 1;
      }
      if (Clock::now() < deadline) {
        WaitSlice(bus_.cv(), lock, deadline);
        continue;
      }
      // Blame the silent nodes that were not themselves waiting for another silent node.
      std::vector<int> blamed;
      for (int m : missing) {
        bool waits_on_missing = false;
        for (const auto& in : entries_[m].node->inputs()) {
          for (int p : producers_[in->topic()]) {
            if (std::find(missing.begin(), missing.end(), p) != missing.end() && RequiredStep(p, m, k) >= 0 &&
                RequiredStep(p, m, k) == static_cast<int64_t>(k)) {
              waits_on_missing = true;
            }
          }
        }
        if (!waits_on_missing) blamed.push_back(m);
      }
      if (blamed.empty()) blamed = missing;
      bool halt = false;
      std::string names;
      for (int b : blamed) {
        const Entry& e = entries_[b];
        names += (names.empty() ? "" : ", ") + Describe(e.name);
        const std::string msg = "node " + Describe(e.name) + " stopped answering: no step-done for step " +
                                std::to_string(k) + " within " + std::to_string(scenario_.node_timeout_s) + " s";
        if (e.on_loss == LossPolicy::kContinue) {
          spdlog::warn("{}; the scenario says continue without it", msg);
          states[e.name].lost = true;
          reports_[e.name].status = "lost";
          reports_[e.name].detail = msg;
          lock.unlock();
          PublishDone(e.name, k, t_k, kNever, msg::NODE_LOST, msg, nullptr);
          lock.lock();
        } else {
          spdlog::error("{}", msg);
          reports_[e.name].status = "lost";
          reports_[e.name].detail = msg;
          halt = true;
        }
      }
      if (halt) {
        abort_reason_ = BlameLocked("node " + names + " stopped answering at step " + std::to_string(k) + " (t=" +
                                    std::to_string(t_k * 1e-9) + " s)");
        lock.unlock();
        PublishBegin(k + 1, t_k, t_k, msg::RUN_ABORTED, {}, abort_reason_);
        return 2;
      }
      deadline = Clock::now() + std::chrono::duration<double>(scenario_.node_timeout_s);
    }
  } else {
    for (const auto& e : entries_) {
      DoneState& st = states[e.name];
      if (st.lost || e.local) continue;
      if (Clock::now() - st.last_heard > std::chrono::duration<double>(scenario_.node_timeout_s)) {
        const std::string msg = "node " + Describe(e.name) + " silent for more than " +
                                std::to_string(scenario_.node_timeout_s) + " s (paced mode)";
        reports_[e.name].status = "lost";
        reports_[e.name].detail = msg;
        if (e.on_loss == LossPolicy::kContinue) {
          spdlog::warn("{}; continuing without it", msg);
          st.lost = true;
        } else {
          abort_reason_ = BlameLocked(msg);
          lock.unlock();
          PublishBegin(k + 1, t_k, t_k, msg::RUN_ABORTED, {}, abort_reason_);
          return 2;
        }
      }
    }
  }
  for (const auto& e : entries_) {
    if (states[e.name].failed) {
      abort_reason_ = states[e.name].detail;
      lock.unlock();
      PublishBegin(k + 1, t_k, t_k, msg::RUN_ABORTED, {}, abort_reason_);
      return 1;
    }
  }
  // The next step: the earliest requested time (lockstep), or one paced step on.
  if (t_k >= scenario_.duration_ns) {
    lock.unlock();
    WriteProgress(t_k, k, true);
    PublishBegin(k + 1, t_k, t_k, msg::RUN_COMPLETE, {}, "");
    return -1;
  }
  int64_t t_next = scenario_.duration_ns;
  if (paced_) {
    t_next = std::min(t_next, t_k + static_cast<int64_t>(std::llround(scenario_.paced_step_s * 1e9)));
  } else {
    for (const auto& e : entries_) {
      const DoneState& st = states[e.name];
      if (!st.lost) t_next = std::min(t_next, st.next_time_ns);
    }
  }
  std::vector<std::string> next_active;
  for (const auto& e : entries_) {
    const DoneState& st = states[e.name];
    if (st.lost) continue;
    const bool due = paced_ ? st.next_time_ns <= t_next : st.next_time_ns == t_next || e.node->every_step();
    if (e.order == IndexOf(scenario_.ClockNode().name) || due) next_active.push_back(e.name);
  }
  lock.unlock();
  WriteProgress(t_next, k + 1, false);
  if (paced_) {
    const auto wall = paced_start_ + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(t_next * 1e-9 / scenario_.pace));
    std::this_thread::sleep_until(wall);
  }
  if (!ClockBeginStep(k + 1, t_next, t_k, next_active)) return 1;
  return -1;
}

void Host::Finish(const std::string& status, const std::string& detail) {
  // Deliver what is still in flight (the end of the run, the last StepDone) before the process exits.
  // After an abort a reader may be gone or hung: do not wait long for its acknowledgement.
  // A recorder may lag behind the loop (it reads every topic): give it time to take the tail of the run.
  const int completed_ms = options_.recorders > 0 ? 15000 : 2000;
  const auto flush_deadline = Clock::now() + std::chrono::milliseconds(status == "completed" ? completed_ms : 300);
  for (auto& s : expected_writers_) {
    const double left = std::chrono::duration<double>(flush_deadline - Clock::now()).count();
    if (left > 0) s.w->Flush(left);
  }
  for (auto& e : entries_) {
    if (!e.local) continue;
    NodeReport& r = reports_[e.name];
    if (r.status == "not-run" || r.status == "completed") {
      r.status = status;
      if (!detail.empty()) r.detail = detail;
    }
    try {
      e.node->Finalize(r.metrics);
    } catch (const std::exception& ex) {
      const std::string why = "node '" + e.name + "' failed to finalize: " + ex.what();
      spdlog::error("{}", why);
      r.status = "failed";
      r.detail = ex.what();
      if (abort_reason_.empty()) abort_reason_ = why;
      finalize_failed_ = true;
    }
  }
  result_ = finalize_failed_ ? "failed" : status;
}

int Host::Run() {
  InitContext init;
  init.out_dir = options_.out_dir;
  init.duration_ns = scenario_.duration_ns;
  init.distributed = bus_.distributed();
  for (auto& e : entries_) {
    if (!e.local) continue;
    try {
      e.node->Initialize(init);
    } catch (const std::exception& ex) {
      abort_reason_ = "node '" + e.name + "' failed to initialize: " + ex.what();
      spdlog::error("{}", abort_reason_);
      reports_[e.name].status = "failed";
      reports_[e.name].detail = abort_reason_;
      return 1;
    }
  }
  if (bus_.distributed()) {
    spdlog::info("waiting for discovery of every process of the scenario");
    if (!WaitMatched()) {
      spdlog::error("{}", abort_reason_);
      return 3;
    }
    // READY says: every endpoint of this process is matched. A VOLATILE reader that matches a
    // writer after a sample was written never gets that sample, so READY is repeated until the
    // clock announces step 0 (the clock's reader may match our writer a little later than we match it).
    const auto deadline = Clock::now() + std::chrono::duration<double>(std::max(20.0, 4 * scenario_.node_timeout_s));
    while (true) {
      for (auto& e : entries_) {
        if (e.local) PublishDone(e.name, 0, 0, 0, msg::NODE_READY, "", &e);
      }
      if (is_clock_ || Clock::now() > deadline) break;
      std::unique_lock<std::mutex> lock(bus_.mutex());
      if (bus_.cv().wait_for(lock, std::chrono::milliseconds(200), [&] { return !begin_sink_->queue.empty(); })) break;
    }
    if (is_clock_ && !WaitReady()) {
      spdlog::error("{}", abort_reason_);
      PublishBegin(0, 0, -1, msg::RUN_ABORTED, {}, abort_reason_);
      return 3;
    }
  }
  if (is_clock_) {
    std::vector<std::string> all;
    for (const auto& e : entries_) all.push_back(e.name);
    spdlog::info("run starts: {} nodes on {} processes, {} mode, {:.3f} s of sim time", entries_.size(),
                 scenario_.Processes().size(), paced_ ? "paced" : "lockstep", scenario_.duration_ns * 1e-9);
    paced_start_ = Clock::now();
    loop_start_ = Clock::now();
    if (!ClockBeginStep(0, 0, -1, all)) {
      Finish("aborted", abort_reason_);
      return 1;
    }
  }
  uint64_t k = 0;
  while (true) {
    msg::StepBegin sb;
    if (!WaitBegin(k, sb)) {
      if (StopRequested()) {   // SIGTERM: finalize (files flushed and closed), write the status, exit non-zero
        abort_reason_ = StopReason();
        spdlog::error("{}", abort_reason_);
        Finish("aborted", abort_reason_);
        return 1;
      }
      abort_reason_ = Blame("the clock (" + Describe(scenario_.ClockNode().name) + ") stopped answering: no step " +
                            std::to_string(k) + " within the timeout");
      spdlog::error("{}", abort_reason_);
      Finish("aborted", abort_reason_);
      return 2;
    }
    if (k == 0 && loop_start_ == Clock::time_point{}) loop_start_ = Clock::now();
    loop_end_ = Clock::now();
    if (sb.state() == msg::RUN_COMPLETE) {
      spdlog::info("run complete after {} steps", k);
      Finish("completed", "");
      return finalize_failed_ ? 1 : 0;   // an output not written whole is a failed run
    }
    if (sb.state() == msg::RUN_ABORTED) {
      if (abort_reason_.empty()) abort_reason_ = sb.reason().to_string();
      spdlog::error("run aborted: {}", sb.reason());
      Finish("aborted", sb.reason().to_string());
      return 1;
    }
    k = sb.header().step();
    steps_ = k + 1;
    last_time_ns_ = sb.header().sim_time_ns();
    SetLogSimTime(sb.header().sim_time_ns(), k);
    {
      std::lock_guard<std::mutex> lock(bus_.mutex());
      for (const auto& name : sb.active_nodes()) {
        auto it = done_sink_->states.find(name.to_string());
        if (it == done_sink_->states.end()) continue;
        it->second.prev_active = it->second.last_active;
        it->second.last_active = static_cast<int64_t>(k);
        ++it->second.active_count;
      }
    }
    std::set<std::string> active;
    for (const auto& a : sb.active_nodes()) active.insert(a.to_string());
    for (auto& e : entries_) {
      if (!e.local || !active.count(e.name) || e.name == clock_name_) continue;
      if (!RunNode(e, k, sb.header().sim_time_ns(), sb.prev_time_ns(), true, nullptr)) {
        if (is_clock_ && abort_reason_.empty()) break;   // a failed node: the clock aborts below
        if (!is_clock_) {
          // Our node failed (reported in its StepDone) or its inputs never came: wait for the clock's verdict.
          continue;
        }
      }
    }
    if (is_clock_) {
      const int rc = ClockFinishStep(sb);
      if (rc >= 0) {
        Finish("aborted", abort_reason_);
        return rc;
      }
    }
    ++k;
  }
}

double Host::loop_wall_s() const { return std::chrono::duration<double>(loop_end_ - loop_start_).count(); }

void Host::WriteStatus(int exit_code) const {
  if (options_.out_dir.empty()) return;
  nlohmann::json j;
  j["process"] = options_.process_name;
  j["exit_code"] = exit_code;
  j["steps"] = steps_;
  j["reason"] = abort_reason_;
  j["loop_wall_s"] = loop_wall_s();
  j["refused_foreign_samples"] = refused_foreign_samples();
  j["sim_time_ns"] = last_time_ns_;   // the last step this host saw announced
  j["result"] = result_;
  for (const auto& e : entries_) {
    if (!e.local) continue;
    const NodeReport& r = reports_.at(e.name);
    j["nodes"][e.name] = {{"steps", r.steps}, {"status", r.status}, {"detail", r.detail}, {"metrics", r.metrics}};
  }
  std::error_code ec;
  fs::create_directories(options_.out_dir + "/status", ec);
  if (ec) throw IoError(ec.value(), options_.out_dir + "/status");
  WriteFileAtomically(options_.out_dir + "/status/" + options_.process_name + ".json", j.dump(2) + "\n");
}

}  // namespace satsim::runtime
