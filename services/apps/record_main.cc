// satsim-record: records every topic of a run into one SQLite file (docs/recording.md).
//   satsim-record --scenario S.yaml --out DIR/record.db [--commit-period-s 0.2] [--best-effort | --taps]
//                 [--until-done] [--status FILE] [--run-id ID]
// The topics and their types come from the scenario's nodes (their declared outputs) and the step
// protocol. Each sample is read in its raw form (runtime/raw_sample.h: the CDR bytes as sent, never
// deserialized) and stored with its header fields. With --taps (the launcher's lockstep runs) the samples
// come instead from every node process's recording tap (satsim/record/tap/<process>: batches of the
// samples each process wrote, as serialized on the bus). The main loop
// commits every commit period, so a recorder killed with SIGKILL leaves a file that lacks at most
// that period. SIGTERM or SIGINT: the last samples are committed and the file is closed.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <deque>
#include <map>
#include <set>
#include <thread>

#include "../recorder/recording.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/dds_bus.h"
#include "satsim/runtime/files.h"
#include "satsim/runtime/host.h"
#include "satsim/runtime/log.h"
#include "satsim/runtime/message_traits.h"
#include "satsim/runtime/topics.h"
#include "satsim_idl_text.h"
#include "satsimPubSubTypes.h"

using namespace satsim;
using Clock = std::chrono::steady_clock;

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int sig) {
  g_stop = true;
  runtime::RequestStop(sig);   // (SATSIM_LINGER's wait sees it)
}

// The readers per topic queue their rows for the main loop (their DDS threads never wait for the database).
struct Queue {
  std::mutex mutex;
  std::deque<recorder::MessageRow> rows;
};

// Samples arrive as their CDR bytes (the raw form of the type): stored verbatim.
std::atomic<bool> g_run_started{false};   // the first StepBegin has arrived

class RecordingSink final : public runtime::SampleSink {
 public:
  // `only_from`: store only the samples these nodes wrote (a tapped run's reader of an external node's topic,
  // which the tapped processes' writes reach through their taps); empty: all.
  RecordingSink(int64_t topic_id, Queue* q, bool step_begin, std::set<std::string> only_from = {})
      : topic_id_(topic_id), queue_(q), step_begin_(step_begin), only_from_(std::move(only_from)) {}
  void OnSample(const void* sample) override {
    if (step_begin_) g_run_started = true;
    const auto& raw = *static_cast<const runtime::RawSample*>(sample);
    const runtime::SampleHeader h = runtime::RawHeader(raw);
    if (!only_from_.empty() && !only_from_.count(h.source_node)) return;
    recorder::MessageRow row;
    row.topic_id = topic_id_;
    row.sim_time_ns = h.sim_time_ns;
    row.step = h.step;
    row.source_node = h.source_node;
    row.recv_wall_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                           std::chrono::system_clock::now().time_since_epoch()).count();
    row.payload = raw.cdr;
    std::lock_guard<std::mutex> lock(queue_->mutex);
    queue_->rows.push_back(std::move(row));
  }

 private:
  int64_t topic_id_;
  Queue* queue_;
  bool step_begin_;
  std::set<std::string> only_from_;
};

// The taps' batches, stored as they arrive (on the DDS thread that delivers them, under the writer's lock:
// each sample goes from the batch into the database with no copy of its own); gaps in a process's batches
// are counted as lost samples.
class TapSink final : public runtime::SampleSink {
 public:
  TapSink(recorder::RecordingWriter* writer, std::mutex* writer_mutex, std::map<std::string, int64_t>* topic_ids)
      : writer_(writer), writer_mutex_(writer_mutex), topic_ids_(topic_ids) {}
  void OnSample(const void* sample) override {
    std::lock_guard<std::mutex> lock(*writer_mutex_);
    if (!error_.empty()) return;   // storage failed: the main loop closes the file
    try {
      Store(*static_cast<const msg::TapBatch*>(sample));
    } catch (const std::exception& e) {
      // Never out of the DDS thread (that aborts the recorder): the main loop reports it and stops.
      error_ = e.what();
    }
  }
  // The first storage error ("" if none). Caller holds the writer's lock.
  const std::string& error() const { return error_; }

 private:
  void Store(const msg::TapBatch& b) {
    const std::string process = b.header().source_node().to_string();
    uint64_t& seen = samples_seen_[process];
    if (b.first_sample() > seen) {
      lost_ += b.first_sample() - seen;
      spdlog::warn("tap of process '{}': samples {}..{} never arrived", process, seen, b.first_sample() - 1);
    }
    seen = b.first_sample() + b.samples().size();
    if (b.last()) finished_.insert(process);
    // The batch's topic list as topic ids; a topic the scenario does not declare is added.
    ids_.clear();
    int step_begin = -1;   // the index of the step protocol's StepBegin in this batch's topics
    for (const msg::TapTopic& topic : b.topics()) {
      auto it = topic_ids_->find(topic.topic());
      if (it == topic_ids_->end()) {
        spdlog::info("tapped topic {} ({}) is not declared by the scenario's nodes: recorded too", topic.topic(),
                     topic.type_name());
        const recorder::TopicRow tr{0, topic.topic(), topic.type_name(), recorder::TypeDescription(topic.type_name()),
                                    topic.qos()};
        it = topic_ids_->emplace(topic.topic(), writer_->AddTopic(tr)).first;
      }
      ids_.push_back(it->second);
      if (topic.topic() == topics::kStepBegin) step_begin = static_cast<int>(ids_.size()) - 1;
    }
    for (const auto& t : b.samples()) {
      if (t.topic() >= ids_.size()) {
        ++lost_;
        spdlog::error("tap of process '{}': a sample names topic {} of {}: dropped", process, t.topic(), ids_.size());
        continue;
      }
      if (t.topic() == step_begin) g_run_started = true;
      const runtime::RawHeaderView h = runtime::ReadRawHeader(t.cdr().data(), t.cdr().size());
      // recv_wall_ns: the write's wall time, in the writing process.
      writer_->Add(ids_[t.topic()], h.sim_time_ns, h.step, h.source_node, t.wall_ns(), t.cdr().data(), t.cdr().size());
    }
    ++batches_;
  }

 public:
  // These three: the caller holds the writer's lock, or the tap readers are gone (no delivery runs).
  uint64_t lost() const { return lost_; }
  // The processes whose final batch has not arrived.
  std::vector<std::string> Unfinished(const std::vector<std::string>& processes) const {
    std::vector<std::string> out;
    for (const auto& p : processes) {
      if (!finished_.count(p)) out.push_back(p);
    }
    return out;
  }
  uint64_t batches() const { return batches_; }

 private:
  recorder::RecordingWriter* writer_;
  std::mutex* writer_mutex_;
  std::map<std::string, int64_t>* topic_ids_;
  std::vector<int64_t> ids_;
  std::map<std::string, uint64_t> samples_seen_;
  std::set<std::string> finished_;
  uint64_t lost_ = 0, batches_ = 0;
  std::string error_;
};

}  // namespace

int main(int argc, char** argv) {
  prctl(PR_SET_PDEATHSIG, SIGTERM);   // the launcher's end is ours: close the file cleanly
  CLI::App app{"satsim-record: record every topic of a run into SQLite"};
  std::string scenario_path, out;
  double commit_period = 0.2;
  app.add_option("--scenario", scenario_path, "scenario YAML file")->required();
  app.add_option("--out", out, "the recording file (replaced)")->required();
  app.add_option("--commit-period-s", commit_period, "commit period [s]");
  bool best_effort = false, taps = false;
  auto* be = app.add_flag("--best-effort", best_effort,
                          "best-effort readers: the writers never wait for the recorder; what it misses is counted");
  app.add_flag("--taps", taps,
               "read the node processes' recording taps (satsim/record/tap/<process>) instead of their topics: the "
               "launcher's choice for lockstep runs, whose processes it starts with SATSIM_RECORD_TAP=1")
      ->excludes(be);
  std::string run_id;
  app.add_option("--run-id", run_id, "the run to record (default: $SATSIM_RUN_ID, which the launcher sets)");
  bool until_done = false;
  app.add_flag("--until-done", until_done,
               "close the recording once every process's final tap batch is in, without waiting for SIGTERM "
               "(docker-compose, where no launcher stops the recorder)")
      ->needs("--taps");
  std::string identity;
  app.add_option("--identity", identity,
                 "a secured run (docs/security.md): the identity folder to join with (default: $SATSIM_IDENTITY, else "
                 "the scenario's dds.security_dir/recorder)");
  std::string status_file;
  app.add_option("--status", status_file,
                 "write the recorder's end here as JSON (result completed|failed, reason, messages, lost_samples), "
                 "atomically, once the file is closed: what `satsim verdict` waits for");
  CLI11_PARSE(app, argc, argv);
  runtime::InitLogging("satsim-record");
  try {
    runtime::LingerRequested();   // (a bad SATSIM_LINGER is refused now, not after the recording)
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  // The end, as `satsim verdict` reads it (DIR/status/recorder.json in docker-compose); then, with
  // SATSIM_LINGER=1, wait to be stopped. Returns rc.
  uint64_t messages_recorded = 0, samples_lost = 0;
  const auto finish = [&](int rc, const std::string& reason) {
    if (!status_file.empty()) {
      nlohmann::json st = {{"process", "recorder"}, {"result", rc == 0 ? "completed" : "failed"}, {"reason", reason},
                           {"messages", messages_recorded}, {"lost_samples", samples_lost}, {"run_id", run_id}};
      try {
        runtime::WriteFileAtomically(status_file, st.dump(2) + "\n");
      } catch (const std::exception& e) {
        spdlog::error("cannot write the recorder's status: {}", e.what());
        if (rc == 0) rc = 1;
      }
    }
    try {
      runtime::LingerUntilStopped();
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      if (rc == 0) rc = 2;
    }
    return rc;
  };
  if (run_id.empty()) {
    const char* env = std::getenv("SATSIM_RUN_ID");
    run_id = env ? env : "";
  }
  // Nothing waits for a tap's recorder (its batches wait for it in the writers' histories): it runs at
  // nice 10, inherited by every thread created later, so that it yields a core to the lockstep loop but
  // still gets its share when other work loads the machine (SCHED_IDLE starved it then: lost batches).
  if (taps && setpriority(PRIO_PROCESS, 0, 10) != 0) spdlog::debug("nice 10 refused: normal priority");
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGINT, OnSignal);
  try {
    const runtime::Scenario sc = runtime::LoadScenario(scenario_path);
    // Every topic of the run: the nodes' outputs and the step protocol, with the number of writers each
    // has (one per output port; the clock's step_begin; one step_done per process).
    std::map<std::string, std::pair<const runtime::TypeOps*, runtime::QosKind>> topics;
    std::map<std::string, int> writers_of;
    topics[topics::kStepBegin] = {&runtime::MessageTraits<msg::StepBegin>::Ops(), runtime::QosKind::kClock};
    writers_of[topics::kStepBegin] = 1;
    for (const auto& p : sc.Processes()) {
      // (In paced mode an external process speaks no step protocol: docs/hardware.md.)
      if (sc.mode == runtime::TimeMode::kPaced && sc.IsExternalProcess(p)) continue;
      const std::string t = std::string(topics::kStepDone) + "/" + p;
      topics[t] = {&runtime::MessageTraits<msg::StepDone>::Ops(), runtime::QosKind::kClock};
      writers_of[t] = 1;
    }
    // External nodes' writes (docs/hardware.md) come through no tap: with --taps their topics are read too.
    // An external program need not create a writer for an output no node of the scenario reads (a device's
    // failure status, say): the recorder waits at start-up only for those that the run itself waits for.
    std::map<std::string, std::set<std::string>> external_writers;   // topic -> the external nodes writing it
    const std::vector<runtime::NodeDeclaration> declared = nodes::ValidateWiring(sc);
    std::set<std::string> consumed;
    for (const auto& node : declared) {
      for (const auto& p : node.ports) {
        if (p.direction == runtime::PortDecl::kIn) consumed.insert(p.topic);
      }
    }
    for (const auto& node : declared) {
      const runtime::NodeSpec* spec = sc.FindNode(node.name);
      for (const auto& p : node.ports) {
        if (p.direction != runtime::PortDecl::kOut) continue;
        topics[p.topic] = {p.ops, p.qos};
        if (!(spec && spec->external && !consumed.count(p.topic))) ++writers_of[p.topic];
        if (spec && spec->external) external_writers[p.topic].insert(node.name);
      }
      if (spec && spec->external && sc.mode == runtime::TimeMode::kLockstep) {
        external_writers[std::string(topics::kStepDone) + "/" + spec->process].insert(node.name);
      }
    }
    recorder::RecordingWriter writer(out);
    writer.SetMeta("scenario", sc.name);
    writer.SetMeta("scenario_file", sc.file);
    writer.SetMeta("epoch_utc", sc.epoch_utc);
    writer.SetMeta("domain_id", std::to_string(runtime::EffectiveDomainId(sc)));
    writer.SetMeta("idl", kSatsimIdl);
    writer.SetMeta("readers", taps ? "taps" : best_effort ? "best_effort" : "reliable");
    writer.SetMeta("run_id", run_id);
    if (sc.fleet()) {   // (satsim-export --spacecraft NAME)
      nlohmann::json fleet = nlohmann::json::object();
      for (const auto& c : sc.spacecraft) fleet[c.name] = c.id;
      writer.SetMeta("spacecraft", fleet.dump());
    }
    runtime::DdsOptions dds = runtime::RunToolOptions(sc, "satsim-record", run_id);
    dds.best_effort_readers = best_effort;   // the run never waits for the recorder (docs/recording.md)
    dds.identity_dir = identity;
    if (!sc.dds.security_dir.empty()) dds.default_identity_dir = sc.dds.security_dir + "/recorder";
    runtime::DdsBus bus(dds);
    writer.SetMeta("security", bus.identity().empty() ? "unsecured" : "secured");
    Queue queue;
    std::vector<std::unique_ptr<RecordingSink>> sinks;
    std::vector<std::unique_ptr<runtime::BusReader>> readers;
    std::vector<std::string> reader_topics;
    std::map<std::string, int64_t> topic_ids;
    for (const auto& [name, tq] : topics) {
      recorder::TopicRow t{0, name, tq.first->type_name, recorder::TypeDescription(tq.first->type_name), runtime::QosKindName(tq.second)};
      const int64_t id = writer.AddTopic(t);
      topic_ids[name] = id;
      std::set<std::string> only_from;
      if (taps) {
        const auto ext = external_writers.find(name);
        if (ext == external_writers.end()) continue;
        only_from = ext->second;
      }
      sinks.push_back(std::make_unique<RecordingSink>(id, &queue, name == topics::kStepBegin, only_from));
      readers.push_back(bus.CreateReader(name, tq.first->raw_ops(), tq.second, sinks.back().get()));
      reader_topics.push_back(name);
    }
    std::vector<std::string> tapped;   // the processes with a tap: satsim's own
    for (const auto& p : sc.Processes()) {
      if (!sc.IsExternalProcess(p)) tapped.push_back(p);
    }
    // The writer is shared by the main loop and the taps' DDS thread: every use of it holds this lock.
    std::mutex writer_mutex;
    TapSink tap_sink(&writer, &writer_mutex, &topic_ids);
    if (taps) {
      for (const auto& p : sc.Processes()) {
        if (sc.IsExternalProcess(p)) continue;
        const std::string name = std::string(topics::kRecordTap) + "/" + p;
        readers.push_back(bus.CreateReader(name, runtime::MessageTraits<msg::TapBatch>::Ops(), runtime::QosKind::kCommand,
                                           &tap_sink));
        reader_topics.push_back(name);
        writers_of[name] = 1;
      }
    }
    writer.Commit();
    // READY once every reader has matched every writer of its topic: the clock waits for it before step 0
    // (the readers are volatile: a sample written before its reader matched would be lost).
    // (Through StepDone's raw form: this participant has registered the type name raw, for its readers.)
    auto ready_writer = bus.CreateWriter(topics::kRecorderReady, runtime::MessageTraits<msg::StepDone>::Ops().raw_ops(),
                                         runtime::QosKind::kClock);
    {
      const auto deadline = Clock::now() + std::chrono::seconds(120);
      const std::vector<std::string>& topic_names = reader_topics;
      while (!g_stop) {
        std::string missing;
        for (size_t i = 0; i < readers.size(); ++i) {
          const int want = writers_of[topic_names[i]];
          if (readers[i]->matched() < want) {
            missing += " " + topic_names[i] + " (" + std::to_string(readers[i]->matched()) + "/" + std::to_string(want) + ")";
          }
        }
        if (missing.empty()) break;
        if (Clock::now() > deadline) {
          spdlog::error("readers still unmatched after 120 s:{}; recording what comes", missing);
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    runtime::RawSample ready;
    {
      msg::StepDone d;
      d.header().source_node("satsim-record");
      d.detail(std::to_string(getpid()));
      d.state(msg::NODE_READY);
      msg::StepDonePubSubType support;
      eprosima::fastrtps::rtps::SerializedPayload_t payload(support.m_typeSize);
      if (!support.serialize(&d, &payload)) throw std::runtime_error("cannot serialize the recorder's READY");
      ready.cdr.assign(payload.data, payload.data + payload.length);
    }
    auto last_ready = Clock::now() - std::chrono::seconds(1);
    spdlog::info("recording {} topics of '{}' on domain {} into {}", topics.size(), sc.name, dds.domain_id, out);
    auto last_commit = Clock::now(), last_log = Clock::now();
    // Stores what the readers per topic have queued; whether anything came.
    const auto drain = [&]() {
      std::deque<recorder::MessageRow> rows;
      {
        std::lock_guard<std::mutex> lock(queue.mutex);
        rows.swap(queue.rows);
      }
      std::lock_guard<std::mutex> lock(writer_mutex);
      for (const auto& r : rows) writer.Add(r);
      return !rows.empty();
    };
    // After SIGTERM: go on until what DDS still holds is in (below).
    Clock::time_point stop_at{}, last_arrival = Clock::now(), taps_done_at{};
    uint64_t batches_seen = 0;
    std::string storage_error;
    while (storage_error.empty()) try {
      // READY, repeated until the run has started (a reader that matches late misses what came before).
      if (!g_run_started && Clock::now() - last_ready >= std::chrono::milliseconds(200)) {
        ready_writer->Write(&ready);
        last_ready = Clock::now();
      }
      if (drain()) last_arrival = Clock::now();
      bool taps_done = false;
      {
        std::lock_guard<std::mutex> lock(writer_mutex);
        if (tap_sink.batches() != batches_seen) {
          batches_seen = tap_sink.batches();
          last_arrival = Clock::now();
        }
        if (std::chrono::duration<double>(Clock::now() - last_commit).count() >= commit_period) {
          writer.Commit();
          last_commit = Clock::now();
        }
        if (std::chrono::duration<double>(Clock::now() - last_log).count() >= 10) {
          spdlog::info("{} messages recorded", writer.messages());
          last_log = Clock::now();
        }
        taps_done = taps && tap_sink.Unfinished(tapped).empty();
      }
      if (g_stop) {
        if (stop_at == Clock::time_point{}) stop_at = Clock::now();
        // Taps: until every process's final batch is in (a process that died sends none: then 3 s of quiet);
        // readers per topic: 0.5 s of quiet. At most 60 s.
        const auto quiet_for = Clock::now() - last_arrival;
        const bool done = taps ? taps_done || quiet_for > std::chrono::seconds(3) : quiet_for > std::chrono::milliseconds(500);
        if (done || Clock::now() - stop_at > std::chrono::seconds(60)) break;
      } else if (until_done && taps_done) {
        // Every final batch is in; the readers stay until the writers are gone (their processes wait for
        // this reader's acknowledgement of the final batch before they let go), at most 10 s.
        if (taps_done_at == Clock::time_point{}) {
          taps_done_at = Clock::now();
          spdlog::info("every process's final tap batch is in (--until-done): closing once their writers are gone");
        }
        bool writers_gone = true;
        for (const auto& r : readers) writers_gone &= r->matched() == 0;
        if (writers_gone || Clock::now() - taps_done_at > std::chrono::seconds(10)) break;
      }
      {
        std::lock_guard<std::mutex> lock(writer_mutex);
        if (!tap_sink.error().empty()) storage_error = tap_sink.error();
      }
      // Readers per topic: their queue is drained often; taps store on their own thread, so the loop only
      // commits (fewer wake-ups on the cores the run uses).
      std::this_thread::sleep_for(std::chrono::milliseconds(taps ? 20 : 5));
    } catch (const recorder::RecordingError& e) {
      storage_error = e.what();
    }
    if (!storage_error.empty()) {
      // A full disk, say: stop storing, keep what was committed (readable), and say so.
      readers.clear();
      std::lock_guard<std::mutex> lock(writer_mutex);
      writer.Abandon();
      spdlog::error("recording stopped: {} (the file keeps what was committed before; the run's recording is "
                    "incomplete)", storage_error);
      std::fprintf(stderr, "satsim-record: recording stopped: %s\n", storage_error.c_str());
      return finish(3, "recording stopped: " + storage_error);
    }
    uint64_t lost = 0;
    for (const auto& r : readers) lost += r->lost();
    readers.clear();   // no DDS thread delivers after this
    drain();
    lost += tap_sink.lost();
    writer.SetMeta("lost_samples", std::to_string(lost));
    if (!bus.identity().empty()) {
      // Which identities took part: the subjects of the run's participants, as authenticated (no key, no path).
      std::set<std::string> subjects = {bus.identity()};
      for (const auto& c : bus.Discovered()) {
        if (c.run_id == run_id && !c.identity.empty()) subjects.insert(c.identity);
      }
      std::string list;
      for (const auto& s : subjects) list += (list.empty() ? "" : "; ") + s;
      writer.SetMeta("security_identities", list);
    }
    if (taps) {
      // A process that ended without its final batch (killed, say): what it wrote last is not here.
      std::string unfinished;
      for (const auto& p : tap_sink.Unfinished(tapped)) unfinished += (unfinished.empty() ? "" : " ") + p;
      writer.SetMeta("taps_unfinished", unfinished);
      if (!unfinished.empty()) {
        spdlog::warn("the taps of process(es) {} sent no final batch: the recording may lack their last samples",
                     unfinished);
      }
    }
    if (lost > 0) {
      spdlog::warn("{} samples never reached the recorder (gaps in the writers' sequence numbers or in the taps' "
                   "sample counts): the recording lacks them", lost);
    }
    const auto closing = Clock::now();
    writer.Close();   // commits and builds the index
    spdlog::info("index built in {:.2f} s", std::chrono::duration<double>(Clock::now() - closing).count());
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    spdlog::info("recording closed: {} messages, {} lost; recorder CPU {:.2f} s user, {:.2f} s system", writer.messages(), lost,
                 ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6, ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6);
    messages_recorded = writer.messages();
    samples_lost = lost;
    return finish(0, "");
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return finish(1, e.what());
  }
}
