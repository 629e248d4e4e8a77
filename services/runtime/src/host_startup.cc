#include "host_internal.h"

#include "satsim/runtime/topic_table.h"

namespace satsim::runtime {

using namespace host_detail;

Host::Host(const Scenario& scenario, std::vector<NodeDeclaration> declarations,
           std::vector<std::unique_ptr<Node>> local_nodes, Bus& bus, const HostOptions& options)
    : scenario_(scenario), bus_(bus), options_(options) {
  Setup(std::move(declarations), std::move(local_nodes));
}

Host::Host(const Scenario& scenario, std::vector<std::unique_ptr<Node>> nodes, const std::set<std::string>& local,
           Bus& bus, const HostOptions& options)
    : scenario_(scenario), bus_(bus), options_(options) {
  std::vector<NodeDeclaration> declarations;
  std::vector<std::unique_ptr<Node>> local_nodes;
  for (auto& n : nodes) {
    declarations.push_back(n->Declaration());
    if (local.count(n->name())) local_nodes.push_back(std::move(n));
  }
  Setup(std::move(declarations), std::move(local_nodes));
}

void Host::Setup(std::vector<NodeDeclaration> declarations, std::vector<std::unique_ptr<Node>> local_nodes) {
  nodes_ = std::move(local_nodes);
  paced_ = scenario_.mode == TimeMode::kPaced;
  begin_sink_ = std::make_unique<BeginSink>(bus_, *this);
  clock_name_ = scenario_.ClockNode().name;
  clock_process_ = scenario_.ClockNode().process;
  done_sink_ = std::make_unique<DoneSink>(bus_, *this);
  std::map<std::string, Node*> built;
  for (const auto& n : nodes_) {
    if (!built.emplace(n->name(), n.get()).second) throw std::invalid_argument("node '" + n->name() + "' is built twice");
  }
  for (size_t i = 0; i < declarations.size(); ++i) {
    const NodeSpec* spec = scenario_.FindNode(declarations[i].name);
    if (!spec) throw std::invalid_argument("node '" + declarations[i].name + "' is not in the scenario");
    Entry e;
    e.name = spec->name;
    e.process = spec->process;
    e.order = static_cast<int>(i);
    e.lookahead = spec->lookahead;
    e.on_loss = spec->on_loss;
    e.external = spec->external;
    e.spacecraft = spec->spacecraft.empty() ? 0 : spec->spacecraft_id;
    e.spacecraft_name = spec->spacecraft;
    auto b = built.find(e.name);
    e.local = b != built.end();
    e.node = e.local ? b->second : nullptr;
    if (e.local) {
      const std::string differs = e.node->Declaration().Difference(declarations[i]);
      if (!differs.empty()) {
        throw std::invalid_argument("node '" + e.name + "' as built differs from its declaration: " + differs);
      }
      built.erase(b);
    }
    e.declaration = std::move(declarations[i]);
    if (e.local && spec->name == clock_name_) is_clock_ = true;
    index_[e.name] = e.order;
    for (const auto& port : e.declaration.ports) {
      if (port.direction == PortDecl::kIn) {
        e.input_topics.push_back(port.topic);
        consumer_processes_[port.topic].insert(e.process);
        consumer_readers_[port.topic].insert({e.process, e.spacecraft});
      } else {
        producers_[port.topic].push_back(e.order);
        if (port.rate == OutputRate::kEveryStep) every_step_.insert({e.order, port.topic});
      }
    }
    entries_.push_back(std::move(e));
    done_sink_->states[entries_.back().name];
    reports_[entries_.back().name];
  }
  if (!built.empty()) throw std::invalid_argument("node '" + built.begin()->first + "' is built but not declared");
  for (auto& e : entries_) {
    e.implied = ImpliedCompletion(e);
    // (Only the clock judges silence, and not that of the nodes it runs itself.)
    if (e.implied && e.local && !is_clock_) liveness_nodes_.push_back(&e);
  }
  for (const auto& e : entries_) {
    for (const auto& topic : e.input_topics) {
      for (int p : producers_[topic]) {
        if (p == e.order) throw std::invalid_argument("node '" + e.name + "' reads its own output " + topic);
      }
    }
  }
  CreateEndpoints();
}

Host::~Host() = default;


// A process whose StepDones travel on their own topic in a run of frames: not the clock's, and every node of it has
// its completion implied by its data (ImpliedCompletion). Its StepDones are then rare (its nodes' first step, a
// liveness StepDone every kLiveness while it waits, a failure, the end) and only the clock's process needs them
// (an implied node's every output that is read is one sample per step, counted without them): in its frame they
// would make the clock's process read every frame of it, data it does not read included, at every step.
bool Host::DonesApart(const std::string& process) const {
  if (process == clock_process_) return false;
  bool any = false;
  for (const auto& e : entries_) {
    if (e.process != process) continue;
    if (!e.implied) return false;
    any = true;
  }
  return any;
}

void Host::CreateEndpoints() {
  const std::vector<std::string> processes = scenario_.Processes();
  std::set<std::string> local_processes;
  for (const auto& e : entries_) {
    if (e.local) local_processes.insert(e.process);
  }
  // Frames (docs/runtime.md "Frames"): a bus with frames hosts one process.
  framed_ = bus_.framed();
  if (framed_ && local_processes.size() != 1) {
    throw std::invalid_argument("a bus with frames hosts one process; this host runs nodes of " +
                                std::to_string(local_processes.size()));
  }
  dones_apart_.clear();
  if (framed_) {
    for (const auto& p : processes) {
      if (DonesApart(p)) dones_apart_.insert(DoneTopic(p));
    }
  }
  // A topic's samples travel in frames unless they are of the telecommand path or state (FrameableTopic), or the
  // StepDones of a process whose nodes are all implied (DonesApart).
  const auto framed_topic = [&](const std::string& topic, QosKind qos) {
    return framed_ && FrameableTopic(topic, qos) && !dones_apart_.count(topic);
  };
  const auto make_writer = [&](const std::string& topic, const TypeOps& ops, QosKind qos, uint16_t spacecraft) {
    return framed_topic(topic, qos) ? bus_.CreateFramedWriter(topic, ops, qos, spacecraft)
                                    : bus_.CreateWriter(topic, ops, qos, spacecraft);
  };
  // A framed topic's readers in the other processes read frames: its own writer has no reader of the run to match.
  const auto readers_of = [&](const std::string& topic, QosKind qos, int readers) {
    return framed_topic(topic, qos) ? 0 : readers;
  };
  // A reader of a framed topic is a sink of the frames (no reader to match); else a reader of the topic.
  const auto add_reader = [&](const std::string& topic, const TypeOps& ops, QosKind qos, SampleSink* sink,
                              uint16_t spacecraft, int writers) {
    if (framed_topic(topic, qos)) {
      bus_.AddFramedSink(topic, ops, sink, spacecraft);
      return;
    }
    readers_.push_back({bus_.CreateReader(topic, ops, qos, sink, spacecraft), writers, topic});
  };
  // A fleet (docs/scenario.md): a process writes its StepDones with one writer per spacecraft its nodes belong to
  // (0: its shared nodes), and a process whose nodes are all of one spacecraft reads only that spacecraft's
  // StepDones (and the shared ones): the flight software of sat3 does not hear the sensors of the seven others.
  // The clock process writes for every spacecraft (it declares any node lost). One spacecraft: one writer each.
  const auto feeds = SpacecraftFeeds;
  std::map<std::string, std::set<uint16_t>> scopes_of;   // process -> the spacecraft of its nodes
  std::set<uint16_t> all_scopes;
  for (const auto& e : entries_) {
    scopes_of[e.process].insert(e.spacecraft);
    all_scopes.insert(e.spacecraft);
  }
  const auto writer_scopes = [&](const std::string& process) {
    return process == clock_process_ ? all_scopes : scopes_of[process];
  };
  const auto reader_scope = [&](const std::set<std::string>& readers) {
    std::set<uint16_t> s;
    for (const auto& p : readers) {
      if (p == clock_process_) return uint16_t{0};   // (the clock hears everyone)
      s.insert(scopes_of[p].begin(), scopes_of[p].end());
    }
    return s.size() == 1 ? *s.begin() : uint16_t{0};
  };
  const uint16_t my_scope = reader_scope(local_processes);
  if (framed_) CreateFrames(processes, writer_scopes, reader_scope, my_scope);

  // Clock topics: the clock writes step_begin, every process reads it; each process writes its own
  // step_done topic, read by the processes that need it (NeedsDonesOf).
  add_reader(topics::kStepBegin, MessageTraits<msg::StepBegin>::Ops(), QosKind::kClock, begin_sink_.get(), 0, 1);
  if (is_clock_) {
    auto w = make_writer(topics::kStepBegin, MessageTraits<msg::StepBegin>::Ops(), QosKind::kClock, 0);
    begin_writer_ = w.get();
    // (In paced mode an external process need not read the clock: docs/hardware.md.)
    int readers = 0;
    for (const auto& p : processes) readers += paced_ && scenario_.IsExternalProcess(p) ? 0 : 1;
    expected_writers_.push_back({std::move(w), readers_of(topics::kStepBegin, QosKind::kClock, readers), topics::kStepBegin});
  }
  if (is_clock_ && options_.recorders > 0) {
    recorder_ready_sink_ = std::make_unique<RecorderReadySink>(bus_);
    readers_.push_back({bus_.CreateReader(topics::kRecorderReady, MessageTraits<msg::StepDone>::Ops(), QosKind::kClock,
                                         recorder_ready_sink_.get()),
                        options_.recorders, topics::kRecorderReady});
  }
  std::set<std::string> done_topics_read;
  for (const auto& mine : local_processes) {
    for (uint16_t scope : writer_scopes(mine)) {
      int readers = 0;
      for (const auto& other : processes) readers += NeedsDonesOf(other, mine) && feeds(scope, reader_scope({other}));
      auto w = make_writer(DoneTopic(mine), MessageTraits<msg::StepDone>::Ops(), QosKind::kClock, scope);
      done_writers_[{mine, scope}] = w.get();
      expected_writers_.push_back({std::move(w), readers_of(DoneTopic(mine), QosKind::kClock, readers), DoneTopic(mine)});
    }
    for (const auto& other : processes) {
      if (!NeedsDonesOf(mine, other) || !done_topics_read.insert(other).second) continue;
      int writers = 0;
      for (uint16_t scope : writer_scopes(other)) writers += feeds(scope, my_scope);
      add_reader(DoneTopic(other), MessageTraits<msg::StepDone>::Ops(), QosKind::kClock, done_sink_.get(), my_scope,
                 writers);
    }
  }
  for (auto& e : entries_) {
    if (e.local) e.done_writer = done_writers_.at({e.process, e.spacecraft});
  }
  // Data topics: one writer per node output; one reader per (topic, spacecraft) in a process (a fleet's
  // spacecraft reader meets only its spacecraft's writers and the shared ones; a shared reader, 0, meets all).
  std::map<std::pair<std::string, uint16_t>, FanOut*> fan_by_topic;
  for (auto& e : entries_) {
    if (!e.local) continue;
    for (const auto& out : e.node->outputs()) {
      auto w = make_writer(out->topic(), out->ops(), out->qos(), e.spacecraft);
      out->Attach(w.get());
      int readers = 0;
      for (const auto& [process, spacecraft] : consumer_readers_[out->topic()]) readers += feeds(e.spacecraft, spacecraft);
      expected_writers_.push_back({std::move(w), readers_of(out->topic(), out->qos(), readers), out->topic()});
    }
    for (const auto& in : e.node->inputs()) {
      FanOut*& fan = fan_by_topic[{in->topic(), e.spacecraft}];
      if (!fan) {
        fanouts_.push_back(std::make_unique<FanOut>(*this, in->topic()));
        fan = fanouts_.back().get();
        int writers = 0;
        for (int p : producers_[in->topic()]) writers += feeds(entries_[p].spacecraft, e.spacecraft);
        add_reader(in->topic(), in->ops(), in->qos(), fan, e.spacecraft, writers);
        // An input that takes samples from outside the scenario (an operator's uplink) also reads its topic, for
        // them: the run's own writers of a framed topic reach it in frames.
        if (in->external() && framed_topic(in->topic(), in->qos())) {
          external_only_.push_back(std::make_unique<ExternalOnly>(*this, *fan));
          readers_.push_back({bus_.CreateReader(in->topic(), in->ops(), in->qos(), external_only_.back().get(),
                                                e.spacecraft),
                              0, in->topic()});
        }
      }
      fan->inputs.push_back(in.get());
    }
  }
}

// The frames (docs/runtime.md "Frames"): this process's frame writer in each partition it writes in, and a frame
// reader of every other process it reads anything framed from (the clock's StepBegin, the StepDones it needs, its
// nodes' inputs), each told what that process's nodes write (anything else in its frames is refused).
template <class WriterScopes, class ReaderScope>
void Host::CreateFrames(const std::vector<std::string>& processes, const WriterScopes& writer_scopes,
                        const ReaderScope& reader_scope, uint16_t my_scope) {
  const auto feeds = SpacecraftFeeds;
  // The framed topics each process writes, and the processes each process reads frames of.
  std::map<std::string, std::set<std::string>> written;
  for (const auto& p : processes) {
    if (!dones_apart_.count(DoneTopic(p))) written[p].insert(DoneTopic(p));
  }
  written[clock_process_].insert(topics::kStepBegin);
  for (const auto& e : entries_) {
    for (const auto& port : e.declaration.ports) {
      if (port.direction == PortDecl::kOut && FrameableTopic(port.topic, port.qos)) written[e.process].insert(port.topic);
    }
  }
  const auto reads_frames_of = [&](const std::string& reader, const std::string& writer) {
    if (reader == writer) return false;
    if (writer == clock_process_ || (NeedsDonesOf(reader, writer) && !dones_apart_.count(DoneTopic(writer)))) return true;
    for (const auto& c : entries_) {
      if (c.process != reader) continue;
      for (const auto& port : c.declaration.ports) {
        if (port.direction != PortDecl::kIn || !FrameableTopic(port.topic, port.qos)) continue;
        auto it = producers_.find(port.topic);
        if (it == producers_.end()) continue;
        for (int p : it->second) {
          if (entries_[p].process == writer && Feeds(p, c.order)) return true;
        }
      }
    }
    return false;
  };
  const auto frame_scopes = [&](const std::string& process) {
    std::set<uint16_t> s = writer_scopes(process);
    if (process == clock_process_) s.insert(0);   // (StepBegin)
    return s;
  };
  std::string mine;
  for (const auto& e : entries_) {
    if (e.local && mine.empty()) mine = e.process;
  }
  for (uint16_t scope : frame_scopes(mine)) {
    int readers = 0;
    for (const auto& other : processes) readers += reads_frames_of(other, mine) && feeds(scope, reader_scope({other}));
    expected_writers_.push_back({bus_.CreateFrameWriter(scope), readers, std::string(topics::kFrame) + "/" + mine, true});
  }
  std::string read, apart;
  for (const auto& other : processes) {
    if (other != mine && dones_apart_.count(DoneTopic(other)) && NeedsDonesOf(mine, other)) {
      apart += (apart.empty() ? "" : ", ") + other;
    }
    if (!reads_frames_of(mine, other)) continue;
    int writers = 0;
    for (uint16_t scope : frame_scopes(other)) writers += feeds(scope, my_scope);
    const std::vector<std::string> topics(written[other].begin(), written[other].end());
    readers_.push_back({bus_.CreateFrameReader(other, my_scope, topics), writers, std::string(topics::kFrame) + "/" + other});
    read += (read.empty() ? "" : ", ") + other;
  }
  spdlog::info("frames: reads those of {}; the StepDones of {} on their own topics (docs/runtime.md \"Frames\")",
               read.empty() ? "no process" : read, apart.empty() ? "no process" : apart);
}

// What a start-up failure should say of the scenario's external processes (none: "").
std::string Host::ExternalHint() const {
  std::string hint;
  for (const auto& p : scenario_.Processes()) {
    if (!scenario_.IsExternalProcess(p)) continue;
    std::string nodes;
    for (const auto& e : entries_) {
      if (e.process == p) nodes += (nodes.empty() ? "" : ", ") + e.name;
    }
    hint += (hint.empty() ? "" : ", ") + ("external process '" + p + "' (nodes: " + nodes + ")");
  }
  if (hint.empty()) return "";
  return "; satsim does not start the " + hint + ": its program must join within " +
         std::to_string(static_cast<int>(scenario_.StartupWaitS())) + " s of the start (runtime.external_wait_s, " +
         "at least 20 s; docs/hardware.md)";
}

bool Host::WaitMatched() {
  // A recorder (satsim-record) reads every topic: wait for it too, so that it misses nothing. (A tapped
  // bus's recorder reads the tap instead; its READY says it has matched every process's tap.)
  if (options_.recorders > 0 && !recorders_added_ && !bus_.tapped()) {
    for (auto& s : expected_writers_) s.expected += s.frame ? 0 : options_.recorders;
    recorders_added_ = true;
  }
  const auto deadline = Clock::now() + std::chrono::duration<double>(scenario_.StartupWaitS());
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
                            " (is every process of the scenario running, on the same domain and run?)" + ExternalHint());
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

bool Host::WaitReady() {
  const auto deadline = Clock::now() + std::chrono::duration<double>(scenario_.StartupWaitS());
  std::unique_lock<std::mutex> lock(bus_.mutex());
  while (true) {
    std::string missing;
    for (const auto& e : entries_) {
      if (paced_ && e.external) continue;   // (paced: an external node speaks no step protocol)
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
      abort_reason_ = BlameLocked("start-up: no ready signal from " + missing + ExternalHint());
      return false;
    }
    bus_.cv().wait_for(lock, std::chrono::milliseconds(50));
  }
}

}  // namespace satsim::runtime
