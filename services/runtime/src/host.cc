#include "host_internal.h"

namespace satsim::runtime {

namespace fs = std::filesystem;
using namespace host_detail;

namespace {
std::atomic<int> g_stop_signal{0};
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


bool Host::EveryStep(int producer, const std::string& topic) const {
  return every_step_.count({producer, topic}) > 0;
}

int Host::IndexOf(const std::string& name) const {
  auto it = index_.find(name);
  return it == index_.end() ? -1 : it->second;
}

std::string Host::Describe(const std::string& node) const {
  const int i = IndexOf(node);
  if (i < 0) return "'" + node + "'";
  return "'" + node + "' (" + (entries_[i].external ? "external process " : "process ") + entries_[i].process + ")";
}

std::string Host::DoneTopic(const std::string& process) { return std::string(topics::kStepDone) + "/" + process; }

// Whether a process needs the StepDone messages of another: the clock needs everyone's, everyone
// needs the clock process's (its other nodes, and LOST notices), and a consumer needs its producers'.
// An external process (docs/hardware.md) reads only its producers' (the plant's StepDone rides on StepBegin),
// and in paced mode no external process writes or reads any.
bool Host::NeedsDonesOf(const std::string& reader_process, const std::string& writer_process) const {
  const bool external_reader = scenario_.IsExternalProcess(reader_process);
  if (paced_ && (external_reader || scenario_.IsExternalProcess(writer_process))) return false;
  if (reader_process == clock_process_ || (writer_process == clock_process_ && !external_reader)) return true;
  for (const auto& c : entries_) {
    if (c.process != reader_process) continue;
    for (const auto& topic : c.input_topics) {
      auto it = producers_.find(topic);
      if (it == producers_.end()) continue;
      for (int p : it->second) {
        if (entries_[p].process == writer_process && !EveryStep(p, topic) && Feeds(p, c.order)) return true;
      }
    }
  }
  return false;
}


// A node's completion of a step is implied by its data when every consumer counts its samples without its StepDone
// and the clock knows the next time it will ask for:
//  - lockstep, a node satsim runs (an external one speaks the protocol itself), not the clock itself;
//  - every output some node of the scenario reads is one sample per step (the count comes from the StepBegins);
//    no reader is external (an external program may count on StepDones);
//  - and either it runs in the clock's process (the clock runs it, so knows when it is done and what it asked for),
//    or: it asks for a fixed interval (Node::AsksFixedInterval), which the clock learns from its first StepDone; at
//    least one of its outputs is read (a reader waits for its data, which bounds how far behind it may fall, and
//    names it when they do not come); and its on_loss is halt (the clock declares lost only nodes it waits for).
bool Host::ImpliedCompletion(const Entry& e) const {
  if (paced_ || e.external || e.name == clock_name_) return false;
  const bool clock_side = e.process == clock_process_;
  if (!clock_side && (!e.declaration.fixed_interval || e.on_loss != LossPolicy::kHalt)) return false;
  bool read = false;
  for (const auto& port : e.declaration.ports) {
    if (port.direction != PortDecl::kOut) continue;
    for (const auto& c : entries_) {
      if (!Feeds(e.order, c.order) ||
          std::find(c.input_topics.begin(), c.input_topics.end(), port.topic) == c.input_topics.end()) {
        continue;
      }
      if (c.external || port.rate != OutputRate::kEveryStep) return false;
      read = true;
    }
  }
  return read || clock_side;
}

bool Host::LivenessDue() const { return !liveness_nodes_.empty() && Clock::now() >= next_liveness_; }

void Host::SendLiveness() {
  const auto now = Clock::now();
  next_liveness_ = now + kLiveness;
  for (Entry* e : liveness_nodes_) {
    if (!e->interval_known || now - e->last_done_sent < kLiveness) continue;
    e->last_done_sent = now;
    PublishDone(e->name, e->last_step, e->last_t_ns, e->own_next_ns, msg::NODE_OK, "", e);
  }
  Send();
}

bool Host::WaitBegin(uint64_t k, msg::StepBegin& out) {
  const double timeout_s = (k == 0 ? scenario_.StartupWaitS() : 2 * scenario_.node_timeout_s);
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  Send();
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
    if (LivenessDue()) {
      lock.unlock();
      SendLiveness();
      lock.lock();
      if (!begin_sink_->queue.empty()) continue;
    }
    Wait(lock, deadline);
  }
}

// Whether producer p's samples can be consumer c's: not when both are nodes of two different spacecraft.
bool Host::Feeds(int p, int c) const {
  return SpacecraftFeeds(entries_[p].spacecraft, entries_[c].spacecraft);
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
      if (!Feeds(p, e.order)) continue;   // another spacecraft's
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
    std::unique_lock<std::mutex> lock(bus_.mutex());
    std::string missing;
    // (The deadline only when the inputs are not all there at once: in one process they always are.)
    Clock::time_point deadline{};
    while (!InputsComplete(e, k, nullptr)) {
      if (deadline == Clock::time_point{}) {
        deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(scenario_.node_timeout_s * 2));
        if (framed_) {   // (what this process wrote so far may be what the inputs wait for)
          lock.unlock();
          Send();
          lock.lock();
          continue;
        }
      }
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
      if (LivenessDue()) {
        lock.unlock();
        SendLiveness();
        lock.lock();
        if (InputsComplete(e, k, nullptr)) break;
      }
      Wait(lock, deadline);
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
      // (Paced mode has no step protocol that counts on it: a node with nothing new, a GNSS receiver without
      // a new truth, says nothing.)
      if (out->rate() == OutputRate::kEveryStep && !paced_ && out->written() != before[i] + 1) {
        throw std::logic_error("output '" + out->port() + "' is declared one sample per step but " +
                               std::to_string(out->written() - before[i]) + " were written");
      }
    }
    if (e.declaration.fixed_interval && !paced_) {
      const int64_t interval = next == kNever ? kNever : next - ctx.t_ns;
      if (!e.interval_known) {
        e.interval_known = true;
        e.interval_ns = interval;
      } else if (interval != e.interval_ns) {
        throw std::logic_error("asked for next time " + std::to_string(next) + " ns, not t + " +
                               (e.interval_ns == kNever ? std::string("never") : std::to_string(e.interval_ns) + " ns") +
                               " as at its first step: it declares a fixed interval (AsksFixedInterval)");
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
  e.own_next_ns = next;
  if (next_out) *next_out = next;
  // An implied node's first step says its interval; after that, a StepDone now and then says it is alive. (On the
  // clock's host: none, the clock ran it.)
  e.last_step = k;
  e.last_t_ns = ctx.t_ns;
  const bool owes = !e.implied || (!is_clock_ && (report.steps == 1 || Clock::now() - e.last_done_sent >= kLiveness));
  if (publish_done && owes) {
    e.last_done_sent = Clock::now();
    PublishDone(e.name, k, ctx.t_ns, next, msg::NODE_OK, "", &e);
  }
  return true;
}


void Host::Finish(const std::string& status, const std::string& detail) {
  OnDriver();   // (the flush waits for acknowledgements that the delivering threads receive)
  Send();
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
      // A fleet's spacecraft node writes its files in the spacecraft's own folder (DIR/<spacecraft>/).
      init.out_dir = options_.out_dir;
      if (!init.out_dir.empty() && !e.spacecraft_name.empty()) {
        init.out_dir += "/" + e.spacecraft_name;
        std::error_code ec;
        fs::create_directories(init.out_dir, ec);
        if (ec) throw IoError(ec.value(), init.out_dir);
      }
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
    const auto deadline = Clock::now() + std::chrono::duration<double>(scenario_.StartupWaitS());
    while (true) {
      for (auto& e : entries_) {
        if (e.local) PublishDone(e.name, 0, 0, 0, msg::NODE_READY, "", &e);
      }
      Send();
      if (is_clock_ || Clock::now() > deadline) break;
      std::unique_lock<std::mutex> lock(bus_.mutex());
      if (bus_.cv().wait_for(lock, std::chrono::milliseconds(200), [&] { return !begin_sink_->queue.empty(); })) break;
    }
    if (is_clock_ && !WaitReady()) {
      spdlog::error("{}", abort_reason_);
      PublishBegin(0, 0, -1, msg::RUN_ABORTED, {}, abort_reason_);
      Send();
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
    if (paced_) pacing_.Add(std::chrono::duration<double>(Clock::now() - paced_start_).count());
  }
  if (!DeliveryThreadsRun()) {
    if (bus_.distributed() && !paced_) spdlog::info("the step loop runs on its own thread (SATSIM_RUN_ON_DELIVERY=0)");
    return StepLoop();
  }
  spdlog::info("the step loop runs on the threads that deliver its samples (docs/runtime.md)");
  int rc = 1;
  fiber_ = std::make_shared<Fiber>([&] { rc = StepLoop(); });
  bus_.SetWaker(fiber_);
  struct Unset {
    Host* h;
    ~Unset() {
      h->bus_.SetWaker(nullptr);
      h->fiber_.reset();
    }
  } unset{this};
  // This thread drives: it starts the loop, carries it on every 20 ms (its deadlines, stop requests, liveness), and
  // runs what must not run on a delivering thread (the end's flush).
  while (!fiber_->done()) fiber_->Drive(std::chrono::milliseconds(20));
  fiber_->Drive(std::chrono::milliseconds(0));   // (rethrows what the loop threw, wherever it ended)
  return rc;
}

bool Host::DeliveryThreadsRun() const {
  if (!bus_.distributed() || paced_) return false;
  const char* env = std::getenv("SATSIM_RUN_ON_DELIVERY");
  return !(env && std::string(env) == "0");
}

void Host::Wait(std::unique_lock<std::mutex>& lock, Clock::time_point deadline) {
  if (!fiber_) {
    WaitSlice(bus_.cv(), lock, deadline);
    return;
  }
  lock.unlock();
  fiber_->Park();
  lock.lock();
}

int Host::StepLoop() {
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
      // Paced: the clock may name a node again before its last step-done has reached it; the node's own
      // host knows the time it asked for and does not run it early.
      if (paced_ && !e.declaration.every_step && sb.header().sim_time_ns() < e.own_next_ns) continue;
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
  if (is_clock_ && paced_) j["pacing"] = pacing_.Summary();   // (docs/runtime.md: hardware in the loop)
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
