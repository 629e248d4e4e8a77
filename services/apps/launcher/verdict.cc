#include "verdict.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>
#include <vector>
#include <cstdlib>
#include <fstream>
#include <map>

#include "recording.h"
#include "satsim/runtime/files.h"
#include "supervisor.h"

namespace satsim::launcher {

nlohmann::json ReadStatus(const std::string& dir, const std::string& process) {
  std::ifstream f(dir + "/status/" + process + ".json");
  if (!f) return nullptr;
  try {
    return nlohmann::json::parse(f);
  } catch (const std::exception&) {
    return nullptr;
  }
}

void MergeStatus(const nlohmann::json& st, const std::string& process, const std::string& how, int exit_code,
                 Outcome& out) {
  if (st.is_null()) return;
  if (st.contains("nodes")) {
    for (auto& [name, n] : st["nodes"].items()) {
      out.nodes[name] = {{"process", process}, {"steps", n.value("steps", 0)}, {"status", n.value("status", "")},
                         {"detail", n.value("detail", "")}, {"exit_status", how}, {"exit_code", exit_code}};
      if (n.contains("metrics") && n["metrics"].is_object()) out.nodes[name]["metrics"] = n["metrics"];
    }
  }
  out.steps = std::max<uint64_t>(out.steps, st.value("steps", 0));
  out.sim_time_s = std::max(out.sim_time_s, st.value("sim_time_ns", int64_t{0}) * 1e-9);
  out.loop_wall_s = std::max(out.loop_wall_s, st.value("loop_wall_s", 0.0));
  out.refused_foreign_samples += st.value("refused_foreign_samples", uint64_t{0});
  if (st.contains("pacing")) out.pacing = st["pacing"];   // (the clock's)
}

nlohmann::json FlatMetrics(const nlohmann::json& nodes) {
  std::map<std::string, int> givers;   // key -> how many nodes give it
  for (const auto& n : nodes) {
    const auto m = n.find("metrics");
    if (m == n.end()) continue;
    for (const auto& kv : m->items()) ++givers[kv.key()];
  }
  nlohmann::json flat = nlohmann::json::object();
  for (const auto& node : nodes.items()) {
    const auto m = node.value().find("metrics");
    if (m == node.value().end()) continue;
    for (const auto& kv : m->items()) flat[givers[kv.key()] == 1 ? kv.key() : node.key() + "." + kv.key()] = kv.value();
  }
  return flat;
}

SummaryMetrics RunMetrics(const runtime::Scenario& sc, const nlohmann::json& nodes) {
  SummaryMetrics out;
  if (!sc.fleet()) {
    out.metrics = FlatMetrics(nodes);
    return out;
  }
  nlohmann::json shared = nlohmann::json::object();
  std::map<std::string, nlohmann::json> of;   // spacecraft -> its nodes
  for (const auto& c : sc.spacecraft) of[c.name] = nlohmann::json::object();
  for (const auto& node : nodes.items()) {
    const runtime::NodeSpec* spec = sc.FindNode(node.key());
    if (spec && !spec->spacecraft.empty()) {
      of[spec->spacecraft][node.key().substr(spec->spacecraft.size() + 1)] = node.value();
      continue;
    }
    // A shared node's figures of one spacecraft ("sat2.contacts": the ground station's) go to that
    // spacecraft's metrics, under the shared node's name; the rest are the fleet's.
    nlohmann::json rest = node.value();
    if (rest.contains("metrics") && rest["metrics"].is_object()) {
      nlohmann::json kept = nlohmann::json::object();
      for (const auto& kv : rest["metrics"].items()) {
        const size_t dot = kv.key().find('.');
        const std::string owner = dot == std::string::npos ? "" : kv.key().substr(0, dot);
        if (!owner.empty() && of.count(owner)) {
          of[owner][node.key()]["metrics"][kv.key().substr(dot + 1)] = kv.value();
        } else {
          kept[kv.key()] = kv.value();
        }
      }
      rest["metrics"] = kept;
    }
    shared[node.key()] = rest;
  }
  out.metrics = FlatMetrics(shared);
  out.by_spacecraft = nlohmann::json::object();
  for (const auto& c : sc.spacecraft) out.by_spacecraft[c.name] = FlatMetrics(of[c.name]);
  // Fleet-wide: the number of spacecraft, and the least and greatest of every number all of them give.
  out.metrics["spacecraft"] = sc.spacecraft.size();
  const nlohmann::json& first = out.by_spacecraft[sc.spacecraft.front().name];
  for (const auto& kv : first.items()) {
    if (!kv.value().is_number()) continue;
    double lo = kv.value().get<double>(), hi = lo;
    bool all = true;
    for (const auto& c : sc.spacecraft) {
      const nlohmann::json& m = out.by_spacecraft[c.name];
      if (!m.contains(kv.key()) || !m[kv.key()].is_number()) {
        all = false;
        break;
      }
      lo = std::min(lo, m[kv.key()].get<double>());
      hi = std::max(hi, m[kv.key()].get<double>());
    }
    if (!all) continue;
    out.metrics["min." + kv.key()] = lo;
    out.metrics["max." + kv.key()] = hi;
  }
  return out;
}

// Whether a process's status says it saw the whole run: "" if so, else why not (the verdict's check,
// docs/reliability.md: exit 0 is not enough; the clock must have reached the scenario's end, and every
// process must have followed it there and closed its files).
std::string IncompleteStatus(const nlohmann::json& st, const std::string& process, const runtime::Scenario& sc,
                             uint64_t clock_steps) {
  if (!st.is_object()) return "process '" + process + "' wrote no status file";
  if (st.value("result", "") != "completed") {
    return "process '" + process + "' ended with result '" + st.value("result", "") + "'" +
           (st.value("reason", "").empty() ? "" : ": " + st.value("reason", ""));
  }
  if (st.value("sim_time_ns", int64_t{-1}) < sc.duration_ns) {
    return "process '" + process + "' ended at t = " + std::to_string(st.value("sim_time_ns", int64_t{-1}) * 1e-9) +
           " s, before the scenario's end (" + std::to_string(sc.duration_ns * 1e-9) + " s)";
  }
  if (st.value("steps", uint64_t{0}) != clock_steps) {
    return "process '" + process + "' saw " + std::to_string(st.value("steps", uint64_t{0})) + " steps, the clock " +
           std::to_string(clock_steps);
  }
  return "";
}

// The run's id (SATSIM_RUN_ID, set by main for every process of the run).
std::string RunId() {
  const char* v = std::getenv("SATSIM_RUN_ID");
  return v ? v : "";
}

// The sim time the run covered: the scenario's duration when it completed, else the last step announced.
static double ReachedS(const runtime::Scenario& sc, const Outcome& o) { return o.ok ? sc.duration_ns * 1e-9 : o.sim_time_s; }

static std::string Fixed1(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

// Whole or absent (a temporary file renamed over it); false, with the reason printed, if it cannot be written.
bool WriteSummary(const runtime::Scenario& sc, const std::string& dir, const std::string& mode, const Outcome& o) {
  const double sim_s = ReachedS(sc, o);
  nlohmann::json j;
  j["run_id"] = RunId();
  j["scenario"] = sc.name;
  j["scenario_file"] = sc.file;
  j["mode"] = mode;
  j["result"] = o.ok ? "completed" : "failed";
  j["error"] = o.error;
  j["sim_duration_s"] = sc.duration_ns * 1e-9;
  j["sim_time_s"] = sim_s;
  j["steps"] = o.steps;
  j["wall_s"] = o.wall_s;
  j["real_time_factor"] = o.wall_s > 0 ? sim_s / o.wall_s : 0.0;
  j["loop_wall_s"] = o.loop_wall_s;
  j["loop_steps_per_second"] = o.loop_wall_s > 0 ? o.steps / o.loop_wall_s : 0.0;
  j["nodes"] = o.nodes;
  const SummaryMetrics m = RunMetrics(sc, o.nodes);
  j["metrics"] = m.metrics;
  if (!m.by_spacecraft.is_null()) j["metrics_by_spacecraft"] = m.by_spacecraft;
  if (!o.recording.is_null()) j["recording"] = o.recording;
  if (!o.pacing.is_null()) j["pacing"] = o.pacing;
  if (o.refused_foreign_samples > 0) j["refused_foreign_samples"] = o.refused_foreign_samples;
  j["security"] = o.security.is_null() ? nlohmann::json{{"secured", false}} : o.security;
  try {
    runtime::WriteFileAtomically(dir + "/summary.json", j.dump(2) + "\n");
    return true;
  } catch (const std::exception& e) {
    spdlog::error("cannot write the summary: {}", e.what());
    std::fprintf(stderr, "satsim: cannot write the summary: %s\n", e.what());
    return false;
  }
}

void PrintSummary(const runtime::Scenario& sc, const std::string& dir, const std::string& mode, const Outcome& o) {
  std::printf("\n%s (%s): %s\n", sc.name.c_str(), mode.c_str(), o.ok ? "completed" : "FAILED");
  if (!o.error.empty()) std::printf("  error: %s\n", o.error.c_str());
  const double sim_s = ReachedS(sc, o);
  std::printf("  %.1f s of sim time%s in %llu steps, %.2f s wall (%.0fx real time); step loop %.0f steps/s\n", sim_s,
              o.ok ? "" : (" of " + Fixed1(sc.duration_ns * 1e-9) + " s").c_str(),
              static_cast<unsigned long long>(o.steps), o.wall_s, o.wall_s > 0 ? sim_s / o.wall_s : 0.0,
              o.loop_wall_s > 0 ? o.steps / o.loop_wall_s : 0.0);
  if (o.pacing.is_object() && o.pacing.contains("lateness_p50_ms")) {
    std::printf("  paced: %llu steps late by p50 %.3f ms, p99 %.3f ms, max %.3f ms; %llu over 1 ms\n",
                static_cast<unsigned long long>(o.pacing.value("steps", uint64_t{0})), o.pacing.value("lateness_p50_ms", 0.0),
                o.pacing.value("lateness_p99_ms", 0.0), o.pacing.value("lateness_max_ms", 0.0),
                static_cast<unsigned long long>(o.pacing.value("late_over_1ms", uint64_t{0})));
  }
  for (auto& [name, n] : o.nodes.items()) {
    std::printf("  node %-14s %-10s %8llu steps  %s\n", name.c_str(), n.value("status", "").c_str(),
                static_cast<unsigned long long>(n.value("steps", 0)), n.value("exit_status", "").c_str());
  }
  const SummaryMetrics metrics = RunMetrics(sc, o.nodes);
  for (auto& [k, v] : metrics.metrics.items()) std::printf("  %-32s %s\n", k.c_str(), v.dump().c_str());
  if (!metrics.by_spacecraft.is_null()) {
    std::printf("  each spacecraft's metrics: metrics_by_spacecraft in summary.json\n");
  }
  std::printf("  summary: %s/summary.json, logs: %s/logs/\n", dir.c_str(), dir.c_str());
}

void CheckRecording(const runtime::Scenario& sc, const std::string& dir, int recorder_exit_code,
                    const std::string& recorder_how, const std::string& recorder_error, std::string& error,
                    Outcome& o) {
  o.recording = {{"file", dir + "/record.db"}, {"exit_status", recorder_how}, {"complete", recorder_exit_code == 0}};
  if (recorder_exit_code != 0 && error.empty()) {
    // The recording is part of the run's output: a run whose recording stopped did not complete.
    error = "the recording is incomplete: satsim-record ended with " + recorder_how + recorder_error;
    spdlog::error("{}", error);
  }
  // How the recorder read the run (taps | reliable), and what it missed, as it counted it.
  try {
    const recorder::RecordingReader rec(dir + "/record.db");
    o.recording["readers"] = rec.Meta("readers");
    const std::string lost = rec.Meta("lost_samples");
    if (!lost.empty()) o.recording["lost_samples"] = std::stoull(lost);
    if (!lost.empty() && lost != "0") spdlog::warn("the recording lacks {} samples (recorder log)", lost);
    const std::string unfinished = rec.Meta("taps_unfinished");
    if (!unfinished.empty()) {
      o.recording["taps_unfinished"] = unfinished;
      spdlog::warn("the recording may lack the last samples of process(es) {} (no final tap batch)", unfinished);
    }
    // Lockstep runs lose nothing by design; paced runs' data topics are best effort (docs/recording.md).
    const bool lost_any = !lost.empty() && lost != "0" && sc.mode == runtime::TimeMode::kLockstep;
    if ((lost_any || !unfinished.empty()) && error.empty()) {
      error = "the recording is incomplete: " +
              (lost_any ? lost + " samples never reached the recorder" : "no final tap batch from " + unfinished);
    }
    if (rec.Meta("run_id") != RunId() && error.empty()) {
      error = "the recording is of run '" + rec.Meta("run_id") + "', not of this run '" + RunId() + "'";
    }
  } catch (const std::exception& e) {
    // A recorder that died leaves no count; its exit status says so.
    if (error.empty()) error = std::string("the recording cannot be read: ") + e.what();
  }
  o.recording["complete"] = o.recording["complete"].get<bool>() && error.empty();
  }

int JudgeRun(const runtime::Scenario& sc, const std::string& dir, bool record, double grace_s,
             const std::atomic<int>& stop) {
  using Clock = std::chrono::steady_clock;
  namespace fs = std::filesystem;
  const auto start = Clock::now();
  std::error_code ec;
  fs::remove(dir + "/summary.json", ec);   // an earlier run's verdict must not stand for this one
  fs::remove_all(dir + "/status", ec);
  fs::create_directories(dir + "/status", ec);
  if (ec) {
    std::fprintf(stderr, "satsim verdict: cannot create %s/status: %s\n", dir.c_str(), ec.message().c_str());
    return 2;
  }
  std::vector<std::string> expected = sc.Processes();
  if (record) expected.push_back("recorder");
  spdlog::info("judging run '{}' of {} in {}: waiting for the status of {}", RunId(), sc.name, dir,
               fmt::format("{}", fmt::join(expected, ", ")));
  std::printf("[satsim] verdict of %s: waiting for %zu processes to end (%s/status/)\n", sc.name.c_str(),
              expected.size(), dir.c_str());
  std::fflush(stdout);
  Clock::time_point first_failure{};
  std::string missing;
  auto last_show = Clock::now();
  bool interrupted = false;
  while (true) {
    missing.clear();
    bool failed = false;
    for (const auto& p : expected) {
      const auto st = ReadStatus(dir, p);
      if (!st.is_object()) {
        missing += (missing.empty() ? "" : ", ") + p;
      } else if (st.value("result", "") != "completed") {
        failed = true;
      }
    }
    if (missing.empty()) break;
    if (failed && first_failure == Clock::time_point{}) first_failure = Clock::now();
    if (first_failure != Clock::time_point{} &&
        Clock::now() - first_failure > std::chrono::duration<double>(grace_s)) {
      break;
    }
    if (stop.load() != 0) {
      interrupted = true;
      break;
    }
    if (Clock::now() - last_show > std::chrono::milliseconds(500)) {
      ShowProgress(dir, start, false);
      last_show = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ShowProgress(dir, start, true);
  Outcome o;
  o.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  std::string error;
  const std::string clock_process = sc.ClockNode().process;
  const auto clock_status = ReadStatus(dir, clock_process);
  const uint64_t clock_steps = clock_status.is_object() ? clock_status.value("steps", uint64_t{0}) : 0;
  for (const auto& p : sc.Processes()) {
    const auto st = ReadStatus(dir, p);
    // (A container's exit code is compose's to see, not ours: the status file is the process's word.)
    MergeStatus(st, p, "container", st.is_object() ? 0 : -1, o);
    if (error.empty()) error = IncompleteStatus(st, p, sc, clock_steps);
    for (const auto& n : sc.nodes) {
      if (n.process == p && !o.nodes.contains(n.name)) {
        o.nodes[n.name] = {{"process", p}, {"steps", 0}, {"status", "no-status"}, {"exit_status", "container"},
                           {"exit_code", -1}};
      }
    }
  }
  if (interrupted) {
    const std::string why = "stopped by signal " + std::to_string(stop.load()) +
                            " before every process had ended (docker-compose stops the others when one container "
                            "ends; no status from: " + missing + ")";
    error = error.empty() ? why : why + "; " + error;
  }
  if (record) {
    const auto rs = ReadStatus(dir, "recorder");
    const bool rec_ok = rs.is_object() && rs.value("result", "") == "completed";
    const std::string rec_how = !rs.is_object() ? "no status" : "result " + rs.value("result", std::string("?"));
    const std::string rec_reason = rs.is_object() && !rs.value("reason", "").empty() ? ": " + rs.value("reason", "") : "";
    CheckRecording(sc, dir, rec_ok ? 0 : 1, rec_how, rec_reason, error, o);
  }
  o.ok = error.empty();
  o.error = error;
  if (!o.ok) spdlog::error("{}", error);
  if (!WriteSummary(sc, dir, "compose", o)) o.ok = false;
  PrintSummary(sc, dir, "compose", o);
  if (o.ok) return 0;
  return interrupted ? 130 : 1;
}

}  // namespace satsim::launcher
