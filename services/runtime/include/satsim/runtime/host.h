// The host: runs the nodes of one process (or all of them, in-process) through the step protocol.
//
// Lockstep (docs/runtime.md): the clock (the host of the plant) announces step k with its time and
// the nodes active at it; every host runs its active nodes in the scenario's execution order, each
// once its inputs for step k are complete (the StepDone of every producer it depends on has
// arrived, and as many samples as that StepDone counts); each node then writes its outputs and a
// StepDone with the next time it needs. The clock waits for every active node's StepDone, then
// announces step k+1 at the earliest requested time. Nodes that stop answering are detected by
// wall-time timeouts and named; the scenario's policy halts the run or drops the node.
// Paced: the clock advances at `pace` x wall time, nodes run on what has arrived, nobody waits.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <mutex>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "satsim/runtime/bus.h"
#include "satsim/runtime/node.h"
#include "satsim/runtime/pacing.h"
#include "satsim/runtime/scenario.h"

namespace satsim::runtime {

// A stop request (a node process's SIGTERM/SIGINT handler calls it; async-signal-safe): every wait of the
// step protocol sees it within 100 ms, the host finalizes its nodes (their files flushed and closed), and
// Run returns non-zero with the reason "stopped by signal N". The clock announces the abort to the others.
void RequestStop(int signal_number);
int StopRequested();   // the signal number, 0 if none

// SATSIM_LINGER=1 (docker/compose.yaml, docs/docker.md): a process that has finished its part of the run
// (status written, files closed) stays until it is stopped (SIGTERM/SIGINT: RequestStop), so that
// docker-compose's --abort-on-container-exit ends the run when the verdict service has judged it, not when
// the first process is done. LingerUntilStopped returns at once without it, or if a stop came already.
bool LingerRequested();   // SATSIM_LINGER: "1" yes, unset/"0" no, anything else: ScenarioError naming it
void LingerUntilStopped();

struct HostOptions {
  std::string process_name;   // "plant", "devices", ... or "inprocess"
  std::string out_dir;        // run folder: status/, progress, node outputs ("" = none)
  int recorders = 0;          // readers beyond the scenario's (satsim-record) every writer waits for at start-up
};

struct NodeReport {
  uint64_t steps = 0;
  std::string status = "not-run";   // completed | failed | lost | aborted | not-run
  std::string detail;
  nlohmann::json metrics = nlohmann::json::object();
};

class Host {
 public:
  // `declarations`: every node of the scenario as its kind declares it (ports as wired, every_step), in
  // execution order; `local_nodes`: the nodes this host runs, built. Only they are built: what the host
  // knows of the others (whom to wait for, who reads what) comes from their declarations.
  Host(const Scenario& scenario, std::vector<NodeDeclaration> declarations,
       std::vector<std::unique_ptr<Node>> local_nodes, Bus& bus, const HostOptions& options);
  // `nodes`: every node of the scenario, built, in execution order; `local`: the names run here (the
  // others are only read for their declarations). The in-process runner's and the tests' form.
  Host(const Scenario& scenario, std::vector<std::unique_ptr<Node>> nodes, const std::set<std::string>& local,
       Bus& bus, const HostOptions& options);
  ~Host();

  // Runs to the end of the scenario. Exit codes: 0 completed, 1 a node failed or the run was aborted,
  // 2 a node or the clock stopped answering (timeout), 3 start-up failed (discovery/matching).
  int Run();

  const std::map<std::string, NodeReport>& reports() const { return reports_; }
  uint64_t steps() const { return steps_; }
  // Wall time of the step loop, from the announcement of step 0 to the end (start-up excluded).
  double loop_wall_s() const;
  const std::string& abort_reason() const { return abort_reason_; }
  // Samples refused because their writer is not the run's process it claims to be (docs/reliability.md).
  uint64_t refused_foreign_samples() const;
  // Writes the process status file DIR/status/<process>.json (atomically; throws IoError naming it).
  void WriteStatus(int exit_code) const;
  // The sim time of the last step announced to this host (the clock's: the last it ran).
  int64_t last_time_ns() const { return last_time_ns_; }

 private:
  struct Entry;
  struct DoneState;
  class BeginSink;
  class DoneSink;
  class FanOut;
  class ExternalOnly;
  class RecorderReadySink;

  using Clock = std::chrono::steady_clock;
  void CreateEndpoints();
  template <class WriterScopes, class ReaderScope>
  void CreateFrames(const std::vector<std::string>& processes, const WriterScopes& writer_scopes,
                    const ReaderScope& reader_scope, uint16_t my_scope);
  bool WaitMatched();
  std::string ExternalHint() const;
  bool WaitReady();
  bool WaitBegin(uint64_t k, msg::StepBegin& out);
  bool InputsComplete(const Entry& e, uint64_t k, std::string* missing) const;
  int64_t RequiredStep(int producer, int consumer, uint64_t k) const;
  // Runs one node for step k; on success *next_out (if given) gets the next time it asked for.
  bool RunNode(Entry& e, uint64_t k, int64_t t_ns, int64_t prev_t_ns, bool publish_done, int64_t* next_out);
  int ClockFinishStep(const msg::StepBegin& sb);
  void HoldToMaxSpeed(int64_t t_ns);   // (the clock) runtime.max_speed
  // Runs the clock's node (the plant) for step k, then announces the step with its StepDone.
  bool ClockBeginStep(uint64_t k, int64_t t_ns, int64_t prev_t_ns, const std::vector<std::string>& active);
  void PublishBegin(uint64_t k, int64_t t_ns, int64_t prev_t_ns, int state, const std::vector<std::string>& active,
                    const std::string& reason, const Entry* clock_entry = nullptr, int64_t clock_next = 0);
  static std::string DoneTopic(const std::string& process);
  bool NeedsDonesOf(const std::string& reader_process, const std::string& writer_process) const;
  void PublishDone(const std::string& node, uint64_t k, int64_t t_ns, int64_t next, int state,
                   const std::string& detail, const Entry* e);
  // Whether a node's completion of a step is implied by its data (lockstep; docs/runtime.md).
  bool ImpliedCompletion(const Entry& e) const;
  // (Not the clock's host) a StepDone for each local implied node not heard of for kLiveness, repeating its
  // last step: says it is alive while its host waits. Caller does not hold the bus mutex.
  void SendLiveness();
  bool LivenessDue() const;   // whether SendLiveness has something to do (a clock read, no lock)
  void Finish(const std::string& status, const std::string& detail);
  // The step loop, from the first StepBegin to the end (Run's exit codes). On a Fiber when DeliveryThreadsRun.
  int StepLoop();
  // Whether the step loop runs on a Fiber that the threads delivering samples carry on (docs/runtime.md "The host on
  // the delivering thread"): distributed lockstep, unless SATSIM_RUN_ON_DELIVERY=0.
  bool DeliveryThreadsRun() const;
  // A wait of the step protocol for what a delivery brings, up to `deadline` (in slices: a stop request is seen
  // within 100 ms). On the Fiber: parks, with the lock released, until the next delivery or the driver's slice.
  void Wait(std::unique_lock<std::mutex>& lock, Clock::time_point deadline);
  // What must not run on a delivering thread (waiting for acknowledgements, sleeping) calls this first.
  void OnDriver() {
    if (fiber_) fiber_->ParkForDriver();
  }
  void WriteProgress(int64_t t_ns, uint64_t k, bool force);
  int IndexOf(const std::string& name) const;
  // Whether the producer's output on `topic` is declared one sample per step.
  bool EveryStep(int producer, const std::string& topic) const;
  std::string Describe(const std::string& node) const;
  // Whether a step-protocol sample's writer belongs to the scenario process `process` (its participant
  // says so); otherwise *why says what it is. In-process writers always do. Caller holds the bus mutex.
  bool WriterIsProcess(const WriterId& w, const std::string& process, std::string* why) const;
  // Counts and logs (once per writer and topic) a refused sample. Caller holds the bus mutex.
  void RefuseForeign(const std::string& topic, const WriterId& w, const std::string& why);
  // "" when nothing was refused; else the foreign writers, for a failed run's reason. Caller holds the bus mutex.
  std::string DisturbanceNote() const;
  // A failure's reason, led by the foreign writers that disturbed the run (if any).
  std::string Blame(const std::string& reason) const;
  std::string BlameLocked(const std::string& reason) const;   // caller holds the bus mutex
  std::string StopReason() const;

  const Scenario& scenario_;
  Bus& bus_;
  HostOptions options_;
  bool recorders_added_ = false;
  void Setup(std::vector<NodeDeclaration> declarations, std::vector<std::unique_ptr<Node>> local_nodes);
  std::vector<std::unique_ptr<Node>> nodes_;   // the local nodes
  std::vector<Entry> entries_;
  std::map<std::string, int> index_;
  std::map<std::string, std::vector<int>> producers_;    // topic -> producer node indices
  bool Feeds(int producer, int consumer) const;          // (not two different spacecraft's nodes)
  std::map<std::string, std::set<std::pair<std::string, uint16_t>>> consumer_readers_;   // topic -> (process, spacecraft)
  std::map<std::string, std::set<std::string>> consumer_processes_;
  std::set<std::pair<int, std::string>> every_step_;      // (producer, topic) declared one sample per step
  std::vector<Entry*> liveness_nodes_;    // (not the clock's host) the local implied nodes (SendLiveness)
  Clock::time_point next_liveness_{};
  bool is_clock_ = false;
  bool paced_ = false;
  bool framed_ = false;   // the bus carries the step's samples in frames (docs/runtime.md "Frames")
  // With frames: the StepDone topics that still travel on their own (DonesApart: of a process whose nodes are all
  // implied, so that the clock's process need not read its frames only for its rare StepDones).
  std::set<std::string> dones_apart_;
  bool DonesApart(const std::string& process) const;
  // Before a wait: what this process wrote goes out (in frames: it waits in them until now). Not with the bus mutex.
  void Send() { if (framed_) bus_.SendFrames(); }
  std::unique_ptr<BeginSink> begin_sink_;
  std::unique_ptr<DoneSink> done_sink_;
  std::unique_ptr<RecorderReadySink> recorder_ready_sink_;
  std::vector<std::unique_ptr<FanOut>> fanouts_;
  std::vector<std::unique_ptr<ExternalOnly>> external_only_;
  std::vector<std::unique_ptr<BusWriter>> writers_;
  // (frame: a process's frame writer, which a recorder does not read.)
  struct WriterSlot { std::unique_ptr<BusWriter> w; int expected; std::string topic; bool frame = false; };
  struct ReaderSlot { std::unique_ptr<BusReader> r; int expected; std::string topic; };
  std::vector<WriterSlot> expected_writers_;   // each writer with the readers it must match
  std::vector<ReaderSlot> readers_;            // each reader with the writers it must match
  BusWriter* begin_writer_ = nullptr;
  std::map<std::pair<std::string, uint16_t>, BusWriter*> done_writers_;   // (process, spacecraft) -> StepDone writer
  std::string clock_name_, clock_process_;
  std::map<std::string, NodeReport> reports_;
  uint64_t steps_ = 0;
  int64_t last_time_ns_ = -1;
  bool finalize_failed_ = false;
  std::string result_ = "not-run";   // completed | aborted | failed (Finish)
  std::string abort_reason_;
  struct Refused { uint64_t count = 0; std::string writer, why; };
  std::map<std::string, Refused> refused_;   // by writer GUID + topic
  uint64_t refused_total_ = 0;
  mutable std::mutex claims_mutex_;   // (taken by DDS delivery threads, with or without the bus mutex)
  mutable std::map<std::array<uint8_t, 12>, std::string> known_processes_;   // participant -> its process
  Clock::time_point last_progress_{};
  bool progress_failed_ = false;
  Clock::time_point paced_start_{};
  PacingRecord pacing_;   // (the clock, paced mode) each step's lateness against the wall clock
  Clock::time_point loop_start_{}, loop_end_{};
  std::shared_ptr<Fiber> fiber_;   // (while the step loop runs on one)
};

}  // namespace satsim::runtime
