// The DDS bus, and the one place in the project that creates DDS participants.
//
// Every participant is created from the project's XML profile (services/runtime/dds/satsim_profiles.xml):
// shared memory plus UDPv4 on 127.0.0.1 only, no multicast, discovery by initial peers on 127.0.0.1
// ("peers") or through a Fast DDS discovery server ("server"). Only the domain id, the participant
// name and the discovery server's address are set in code.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "satsim/runtime/bus.h"
#include "satsim/runtime/run_id.h"
#include "satsim/runtime/scenario.h"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Publisher;
class Subscriber;
class Topic;
}  // namespace eprosima::fastdds::dds

namespace satsim::runtime {

struct DdsOptions {
  int domain_id = 0;
  std::string participant_name;          // shows in discovery; the process name
  // The run this participant belongs to (docs/reliability.md): its publisher and subscriber are in the
  // partition "satsim.run.<run_id>", so endpoints of other runs on the same domain never match, and its
  // USER_DATA says "satsim.run=<id>;process=<process>;scenario=<scenario>". Empty: $SATSIM_RUN_ID (the
  // launcher sets it for every process it starts), else no partition (the default one; benchmarks).
  std::string run_id;
  std::string process;                   // the scenario process this participant hosts ("" for tools)
  std::string scenario;                  // the scenario's name, announced for `satsim-ground uplink`
  std::string discovery = "peers";       // peers | server
  std::string server_host = "127.0.0.1"; // discovery server (server mode)
  int server_port = 11811;
  bool paced = false;                    // data topics BEST_EFFORT (paced mode)
  // Best-effort readers (satsim-record --best-effort): the writers neither wait for them nor keep samples for
  // them; what they miss is counted from the writers' sequence numbers (BusReader::lost).
  bool best_effort_readers = false;
  // A recording tap in a node process (lockstep runs of the launcher; docs/recording.md): the process's
  // name. Every sample written through this bus is also copied as serialized, and the copies are written
  // in batches (TapBatch) on satsim/record/tap/<process> every tap_period_s, for satsim-record --taps:
  // the recorder then costs the loop one batch per period instead of one delivery per sample.
  std::string tap_process;
  double tap_period_s = 0.05;
  // How many readers (the recorder; the console when the launcher starts one) the tap waits for before it ships
  // its first batch: the batches are volatile, so a reader that matches after one was shipped never gets it.
  int tap_readers = 1;
  // DDS Security (docs/security.md): the identity folder this participant authenticates with (see
  // security/identity.h); empty: $SATSIM_IDENTITY, else an unsecured participant. The folder is checked
  // before the participant is made: a missing or broken file is an error naming it.
  std::string identity_dir;
  // The identity folder when neither identity_dir nor $SATSIM_IDENTITY names one: a scenario process's
  // dds.security_dir/<role> (empty: unsecured).
  std::string default_identity_dir;
  // A fleet's run (docs/scenario.md, "Several spacecraft"): a spacecraft's endpoints are in the partition
  // "<run partition>/sc<id>" only, the shared ones in "<run partition>" and "<run partition>/sc*", so that a
  // spacecraft's readers never even match another spacecraft's writers (no sample of theirs is sent to them).
  bool fleet = false;
  // Frames (docs/runtime.md "Frames"): the host sends what this process writes between two of its waits as one
  // sample per partition on satsim/frame/<process>, and reads the other processes' frames instead of their topics.
  // Every process of a run must agree: node processes take it from the scenario (UsesFrames).
  bool frames = false;
};

// Whether a scenario's processes exchange frames (docs/runtime.md "Frames"): in lockstep runs whose processes are
// all satsim's (an external program speaks the per-topic protocol, docs/hardware.md), unless $SATSIM_FRAMES is 0
// (every sample on its own topic, as before frames: for comparisons).
bool UsesFrames(const Scenario& sc);

// The options of a tool that joins a run of scenario `sc` (the recorder, the console): its domain, the
// run's partition, the scenario's discovery, best-effort data topics in paced runs.
DdsOptions RunToolOptions(const Scenario& sc, const std::string& participant_name, const std::string& run_id);

// The profile file in force: $SATSIM_DDS_PROFILE, else the one installed beside the binaries,
// else the source tree's.
std::string DdsProfilePath();

// What one participant takes of /dev/shm with the profile in force ("server": the discovery-server client's
// profile, else the peers'): its shared-memory transport's segment, with Fast DDS's bookkeeping in it, and its
// port; 0 if the profile has no shared-memory transport. A participant that cannot have it dies of SIGBUS.
uint64_t SharedMemoryPerParticipant(const std::string& discovery);

class DdsBus final : public Bus {
 public:
  explicit DdsBus(const DdsOptions& options);
  ~DdsBus() override;
  std::unique_ptr<BusWriter> CreateWriter(const std::string& topic, const TypeOps& type, QosKind qos,
                                          uint16_t spacecraft = 0) override;
  std::unique_ptr<BusReader> CreateReader(const std::string& topic, const TypeOps& type, QosKind qos,
                                          SampleSink* sink, uint16_t spacecraft = 0) override;
  bool distributed() const override { return true; }
  bool tapped() const override { return tap_ != nullptr; }
  bool framed() const override { return frames_ != nullptr; }
  std::unique_ptr<BusWriter> CreateFrameWriter(uint16_t spacecraft) override;
  std::unique_ptr<BusReader> CreateFrameReader(const std::string& process, uint16_t spacecraft,
                                               const std::vector<std::string>& topics) override;
  std::unique_ptr<BusWriter> CreateFramedWriter(const std::string& topic, const TypeOps& type, QosKind qos,
                                                uint16_t spacecraft = 0) override;
  void AddFramedSink(const std::string& topic, const TypeOps& type, SampleSink* sink, uint16_t spacecraft = 0) override;
  void SendFrames() override;
  uint64_t refused_frame_samples() const override;
  // Writes what the tap still holds as its final batch and waits (at most timeout_s) until the recorder
  // has acknowledged every batch; false if it has not. Without a tap: true at once. The destructor calls it.
  bool FinishTap(double timeout_s);
  eprosima::fastdds::dds::DomainParticipant* participant() { return participant_; }
  bool WriterClaim(const WriterId& writer, ParticipantClaim* claim) const override;
  std::string DescribeWriter(const WriterId& writer) const override;
  // Every other satsim participant discovered on the domain so far, whatever run it belongs to
  // (participant discovery is not partitioned): what `satsim-ground uplink` looks for a run in.
  std::vector<ParticipantClaim> Discovered() const;
  const std::string& run_id() const { return options_.run_id; }
  // The subject of this participant's certificate ("CN=fsw,O=satsim"), "" when unsecured.
  const std::string& identity() const { return identity_; }
  class Tap;   // the recording tap (dds_bus.cc)
  class Watcher;   // participant discovery (dds_bus.cc)
  class Frames;    // the frames (dds_frames.h)

 private:
  eprosima::fastdds::dds::Topic* GetTopic(const std::string& name, const TypeOps& type);
  void Teardown();   // deletes the participant and everything in it (destructor; a constructor that fails)
  // Why a secured writer or reader could not be made, for its error (Fast DDS only logs it).
  std::string Refusal(const char* what) const;
  DdsOptions options_;
  std::string identity_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;     // shared endpoints
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  // (A fleet: one publisher and one subscriber per spacecraft, made when first needed.)
  eprosima::fastdds::dds::Publisher* PublisherFor(uint16_t spacecraft);
  eprosima::fastdds::dds::Subscriber* SubscriberFor(uint16_t spacecraft);
  std::map<uint16_t, eprosima::fastdds::dds::Publisher*> spacecraft_publishers_;
  std::map<uint16_t, eprosima::fastdds::dds::Subscriber*> spacecraft_subscribers_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::unique_ptr<Tap> tap_;
  std::unique_ptr<Frames> frames_;
  std::unique_ptr<Watcher> watcher_;
};

}  // namespace satsim::runtime
