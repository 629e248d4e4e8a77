#include "host_internal.h"

namespace satsim::runtime {

using namespace host_detail;

void host_detail::ReportUnknownSource(const std::string& source, const std::string& where, const std::string& file) {
  static std::mutex mutex;
  static std::set<std::string> seen;
  std::lock_guard<std::mutex> lock(mutex);
  if (seen.insert(where + "|" + source).second) {
    spdlog::error("{}: message from unknown node '{}' (not in scenario {}): dropped", where, source, file);
  }
}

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
  UpdateCounts(st.counts, sb.clock_written());
}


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

}  // namespace satsim::runtime
