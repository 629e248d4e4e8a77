#include "host_internal.h"

namespace satsim::runtime {

using namespace host_detail;

bool Host::ClockBeginStep(uint64_t k, int64_t t_ns, int64_t prev_t_ns, const std::vector<std::string>& active) {
  Entry& clock = entries_[IndexOf(clock_name_)];
  int64_t next = kNever;
  if (!RunNode(clock, k, t_ns, prev_t_ns, false, &next)) {
    PublishBegin(k, t_ns, prev_t_ns, msg::RUN_ABORTED, {}, abort_reason_);
    Send();
    return false;
  }
  PublishBegin(k, t_ns, prev_t_ns, msg::RUN_RUNNING, active, "", &clock, next);
  Send();   // (the step's start: every process waits for it)
  return true;
}

// The cumulative per-topic counts of a node's outputs, as StepDone carries them.
static std::vector<msg::TopicCount> OutputCounts(const Node& node) {
  std::vector<msg::TopicCount> counts;
  counts.reserve(node.outputs().size());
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
  // A local node's own writer; a node the clock declares lost, the clock process's for its spacecraft.
  BusWriter* w = e ? e->done_writer : done_writers_.at({clock_process_, entries_[IndexOf(node)].spacecraft});
  w->Write(&d);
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
  Send();
  std::unique_lock<std::mutex> lock(bus_.mutex());
  auto& states = done_sink_->states;
  if (!paced_) {
    auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(scenario_.node_timeout_s));
    while (true) {
      std::vector<int> missing;
      bool any_failed = false;
      for (const auto& e : entries_) any_failed |= states[e.name].failed;
      if (any_failed) break;   // no point waiting: the run aborts below
      for (const auto& e : entries_) {
        const DoneState& st = states[e.name];
        // (An implied node is waited for at its first step only: its data say the rest, to its consumers; one of
        // the clock's process ran before this.)
        if (active.count(e.name) && !st.lost && !st.failed && st.last_step < static_cast<int64_t>(k) &&
            !(e.implied && (st.interval_known || e.local))) {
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
        Wait(lock, deadline);
        continue;
      }
      // The silent: the nodes missing, and the implied nodes of other processes not heard of (not even a liveness
      // StepDone, which a waiting host sends every kLiveness) within the timeout.
      std::vector<int> silent = missing;
      for (const auto& e : entries_) {
        const DoneState& st = states[e.name];
        if (e.implied && !e.local && st.interval_known && !st.lost &&
            Clock::now() - st.last_heard > std::chrono::duration<double>(scenario_.node_timeout_s)) {
          silent.push_back(e.order);
        }
      }
      const auto is_silent = [&](int p) { return std::find(silent.begin(), silent.end(), p) != silent.end(); };
      // Blame the silent nodes that were not themselves waiting for another silent node.
      std::vector<int> blamed;
      for (int m : silent) {
        bool waits_on_silent = false;
        for (const auto& topic : entries_[m].input_topics) {
          for (int p : producers_[topic]) {
            // (m waits for p when p's data of a step it has not said it did are due to m.)
            if (Feeds(p, m) && is_silent(p) && RequiredStep(p, m, k) > states[entries_[p].name].last_step) {
              waits_on_silent = true;
            }
          }
        }
        if (!waits_on_silent) blamed.push_back(m);
      }
      if (blamed.empty()) blamed = missing;
      bool halt = false;
      std::string names;
      for (int b : blamed) {
        const Entry& e = entries_[b];
        names += (names.empty() ? "" : ", ") + Describe(e.name);
        const std::string msg =
            e.implied && states[e.name].interval_known
                ? "node " + Describe(e.name) + " stopped answering: not heard of for " +
                      std::to_string(scenario_.node_timeout_s) + " s, its last step-done for step " +
                      std::to_string(states[e.name].last_step)
                : "node " + Describe(e.name) + " stopped answering: no step-done for step " + std::to_string(k) +
                      " within " + std::to_string(scenario_.node_timeout_s) + " s";
        if (e.on_loss == LossPolicy::kContinue) {
          spdlog::warn("{}; the scenario says continue without it", msg);
          states[e.name].lost = true;
          reports_[e.name].status = "lost";
          reports_[e.name].detail = msg;
          lock.unlock();
          PublishDone(e.name, k, t_k, kNever, msg::NODE_LOST, msg, nullptr);
          Send();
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
      deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(scenario_.node_timeout_s));
    }
  } else {
    for (const auto& e : entries_) {
      DoneState& st = states[e.name];
      if (st.lost || e.local || e.external) continue;   // (an external node owes no step-done in paced mode)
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
  // An implied node active at this step asks for t_k + its interval (the host that runs it holds it to that), or,
  // in the clock's process, what it returned.
  for (const auto& e : entries_) {
    if (!e.implied || !active.count(e.name)) continue;
    DoneState& st = states[e.name];
    if (e.local) st.next_time_ns = e.own_next_ns;
    else if (st.interval_known) st.next_time_ns = st.interval_ns == kNever ? kNever : t_k + st.interval_ns;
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
    const bool due = paced_ ? st.next_time_ns <= t_next : st.next_time_ns == t_next || e.declaration.every_step;
    if (e.order == IndexOf(scenario_.ClockNode().name) || due) next_active.push_back(e.name);
  }
  lock.unlock();
  WriteProgress(t_next, k + 1, false);
  if (paced_) {
    const auto wall = paced_start_ + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(t_next * 1e-9 / scenario_.pace));
    std::this_thread::sleep_until(wall);
    if (!ClockBeginStep(k + 1, t_next, t_k, next_active)) return 1;
    pacing_.Add(std::chrono::duration<double>(Clock::now() - wall).count());
    return -1;
  }
  if (scenario_.max_speed > 0) HoldToMaxSpeed(t_next);
  if (!ClockBeginStep(k + 1, t_next, t_k, next_active)) return 1;
  return -1;
}

// runtime.max_speed: the step at sim time t is announced no earlier than the loop's start + t / max_speed (wall),
// but never more than half the node timeout after its previous one (the other processes wait for the announcement
// that long without a word): a coast of hours at a low limit goes faster than the limit says.
void Host::HoldToMaxSpeed(int64_t t_ns) {
  OnDriver();   // (a delivering thread that sleeps delays everything this process receives)
  const auto wall = loop_start_ + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(t_ns * 1e-9 / scenario_.max_speed));
  const auto until = std::min(wall, Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                       std::chrono::duration<double>(scenario_.node_timeout_s / 2)));
  while (!StopRequested()) {
    const auto now = Clock::now();
    if (now >= until) break;
    std::this_thread::sleep_for(std::min<Clock::duration>(until - now, std::chrono::milliseconds(100)));
  }
}

}  // namespace satsim::runtime
