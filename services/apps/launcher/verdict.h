// A run's verdict (docs/reliability.md): what every process's status file says, whether each followed the
// clock to the scenario's end, whether the recording is whole; summary.json, written atomically, and the
// printed summary. Shared by `satsim run` (which also knows its children's exit codes) and `satsim verdict`
// (which judges a run someone else started, e.g. docker-compose, from the files alone).
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdint>
#include <string>

#include "satsim/runtime/scenario.h"

namespace satsim::launcher {

struct Outcome {
  bool ok = false;
  std::string error;
  uint64_t steps = 0;
  double sim_time_s = 0;    // the latest step's sim time any process saw announced (of a failed run: where it stopped)
  double wall_s = 0;
  double loop_wall_s = 0;   // the clock's step loop only (start-up and shut-down excluded)
  nlohmann::json nodes = nlohmann::json::object();
  nlohmann::json recording = nullptr;
  uint64_t refused_foreign_samples = 0;   // step-protocol samples from writers outside the run
  nlohmann::json security = nullptr;      // a secured run: its folder and the identities' subjects
  nlohmann::json pacing = nullptr;        // paced mode: the clock's lateness against the wall clock
};

// Every node's metrics (nodes.<name>.metrics), flat, for summary.json's `metrics`: a key given by one node
// as it is; a key two nodes give (two monitors' fsw_final_w_perp_degps) as "<node>.<key>" for each.
nlohmann::json FlatMetrics(const nlohmann::json& nodes);

// summary.json's `metrics` and, for a fleet (docs/scenario.md), `metrics_by_spacecraft`: each spacecraft's nodes'
// metrics (FlatMetrics of its nodes, named without the spacecraft's prefix, so the keys are a single
// spacecraft's), and in `metrics` the shared nodes' metrics, `spacecraft` (how many) and, for every number all
// the spacecraft give, "min.<key>" and "max.<key>" over the fleet. A single spacecraft: FlatMetrics, no
// by_spacecraft (null).
struct SummaryMetrics {
  nlohmann::json metrics = nlohmann::json::object();
  nlohmann::json by_spacecraft = nullptr;
};
SummaryMetrics RunMetrics(const runtime::Scenario& sc, const nlohmann::json& nodes);

// DIR/status/PROCESS.json, or null if absent or not JSON.
nlohmann::json ReadStatus(const std::string& dir, const std::string& process);

// Adds a process's status (its nodes, metrics, steps) to the outcome; `how` and `exit_code` say how it ended.
void MergeStatus(const nlohmann::json& st, const std::string& process, const std::string& how, int exit_code,
                 Outcome& out);

// Whether a process's status says it saw the whole run: "" if so, else why not (exit 0 is not enough: the
// clock must have reached the scenario's end, and every process must have followed it there).
std::string IncompleteStatus(const nlohmann::json& st, const std::string& process, const runtime::Scenario& sc,
                             uint64_t clock_steps);

// The run's id (SATSIM_RUN_ID: set by `satsim run` for every process of its run).
std::string RunId();

// Checks DIR/record.db as the recorder left it: how it read the run, what it lost, whether every tap's final
// batch came, whether it is this run's. Fills o.recording; sets `error` (if still empty) to why the
// recording is incomplete. `recorder_exit_code`, `recorder_how` ("exit 0"), `recorder_error` (": its first
// error line", or ""): the recorder's end, as far as known.
void CheckRecording(const runtime::Scenario& sc, const std::string& dir, int recorder_exit_code,
                    const std::string& recorder_how, const std::string& recorder_error, std::string& error,
                    Outcome& o);

// summary.json, whole or absent (a temporary file renamed over it); false, with the reason printed, if it
// cannot be written.
bool WriteSummary(const runtime::Scenario& sc, const std::string& dir, const std::string& mode, const Outcome& o);
void PrintSummary(const runtime::Scenario& sc, const std::string& dir, const std::string& mode, const Outcome& o);

// `satsim verdict SCENARIO --out DIR`: judges a run whose processes someone else started (docker-compose:
// docker/compose.yaml, docs/docker.md) from its files alone. It removes DIR's old summary.json and status/,
// waits for every process of the scenario (and the recorder, unless !record) to write its status, gives
// `grace_s` to the others once one has failed, and writes summary.json (mode "compose") as `satsim run`
// does. `stop` (a signal number, set by the caller's handler) ends the wait: compose stops this service
// when another container ends first; the verdict then says which statuses are missing. Exit code: 0 only
// when the run is complete, 1 if not, 130 if stopped before the run ended.
int JudgeRun(const runtime::Scenario& sc, const std::string& dir, bool record, double grace_s,
             const std::atomic<int>& stop);

}  // namespace satsim::launcher
