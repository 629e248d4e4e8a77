// A node: a block with declared input and output ports and a schedule (Drake system / F Prime
// component style). It runs wired in-process or behind DDS; nothing in a node knows which.
//
//   class MyNode : public Node {
//    public:
//     MyNode(...) : Node(name, spacecraft_id) {
//       truth_ = &DeclareInput<msg::PlantTruth>("truth", topics::kPlantTruth);
//       out_ = &DeclareOutput<msg::FswStatus>("status", topics::kFswStatus);
//     }
//     int64_t Step(const StepContext& ctx) override {   // read inputs, call the algorithm, write
//       for (const auto& s : truth_->samples()) ...;
//       out_->Write(status);
//       return ctx.t_ns + period_ns_;                      // the next time this node must run
//     }
//   };
//
// Input delivery rule (docs/runtime.md): at step k a node receives every sample written at a step
// j < k, and the samples written at step k by nodes that come before it in the execution order and
// have no lookahead. Samples are delivered in (step, producer order, write order).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "satsim/runtime/bus.h"
#include "satsim/runtime/message_traits.h"

namespace satsim::runtime {

inline constexpr int64_t kNever = std::numeric_limits<int64_t>::max();

struct StepContext {
  int64_t t_ns = 0;         // [ns] sim time of this step
  uint64_t step = 0;        // step number
  int64_t prev_t_ns = -1;   // [ns] sim time of the previous step of the run (-1 at step 0)
  double t() const { return static_cast<double>(t_ns) * 1e-9; }
};

struct InitContext {
  std::string out_dir;      // the run's output folder ("" when none)
  int64_t duration_ns = 0;  // [ns] scenario length
  bool distributed = false;
};

class Node;

// ---------------------------------------------------------------------------------------- inputs
class InputBase : public SampleSink {
 public:
  InputBase(std::string port, std::string topic, const TypeOps& ops, QosKind qos)
      : port_(std::move(port)), topic_(std::move(topic)), ops_(ops), qos_(qos) {}
  const std::string& port() const { return port_; }
  const std::string& topic() const { return topic_; }
  // Wiring (the scenario's `wiring: {port: topic}`, applied before the host creates any endpoint).
  void BindTopic(std::string topic) { topic_ = std::move(topic); }
  const TypeOps& ops() const { return ops_; }
  QosKind qos() const { return qos_; }
  // An external input also takes samples from writers outside the scenario (an operator's console:
  // `satsim-ground uplink`), delivered at the node's first step after they arrive. Only for command
  // inputs whose arrival time is an operator's act, not part of the deterministic loop.
  bool external() const { return external_; }
  void AcceptExternal() { external_ = true; }
  // Several spacecraft (docs/scenario.md): a spacecraft's node reads only its own spacecraft's instances; the
  // others' samples are counted as received (the step protocol counts what each producer wrote) and dropped.
  // 0: every instance (a single spacecraft's nodes, a fleet's shared nodes).
  uint16_t spacecraft_filter() const { return spacecraft_filter_; }
  void ReadOnlySpacecraft(uint16_t id) { spacecraft_filter_ = id; }
  uint64_t other_spacecraft_samples() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return other_spacecraft_;
  }

  // Host side. The eligibility predicate gets (source node, step) and answers kDeliver, kKeep
  // (not yet: stays pending) or kDrop (e.g. a sample from a node the scenario does not know).
  enum Verdict { kKeep, kDeliver, kDrop };
  using Eligible = std::function<Verdict(const std::string& source, uint64_t step)>;
  using Order = std::function<int(const std::string& source)>;
  virtual void Release(const Eligible& eligible, const Order& order) = 0;
  uint64_t received_from(const std::string& source) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = received_.find(source);
    return it == received_.end() ? 0 : it->second;
  }

 protected:
  void CountReceived(const std::string& source) { ++received_[source]; }
  // (Caller holds mutex_.) Whether a sample of that key is this input's; counts the others.
  bool OwnSpacecraft(uint16_t id) {
    if (spacecraft_filter_ == 0 || id == spacecraft_filter_) return true;
    ++other_spacecraft_;
    return false;
  }
  mutable std::mutex mutex_;

 private:
  std::string port_, topic_;
  const TypeOps& ops_;
  QosKind qos_;
  bool external_ = false;
  uint16_t spacecraft_filter_ = 0;
  uint64_t other_spacecraft_ = 0;
  std::map<std::string, uint64_t> received_;
};

template <class T>
class Input final : public InputBase {
 public:
  Input(std::string port, std::string topic, QosKind qos)
      : InputBase(std::move(port), std::move(topic), MessageTraits<T>::Ops(), qos) {}

  // The samples delivered for the present step, in delivery order.
  const std::vector<T>& samples() const { return ready_; }
  // The most recent sample ever delivered (nullptr before the first).
  const T* latest() const { return has_latest_ ? &latest_ : nullptr; }

  void OnSample(const void* sample) override {
    const T& s = *static_cast<const T*>(sample);
    std::lock_guard<std::mutex> lock(mutex_);
    CountReceived(s.header().source_node().to_string());
    if (OwnSpacecraft(s.spacecraft_id())) pending_.push_back(s);
  }

  void Release(const Eligible& eligible, const Order& order) override {
    ready_.clear();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto it = pending_.begin(); it != pending_.end();) {
        const Verdict v = eligible(it->header().source_node().to_string(), it->header().step());
        if (v == kDeliver) ready_.push_back(std::move(*it));
        if (v == kKeep) {
          ++it;
        } else {
          it = pending_.erase(it);
        }
      }
    }
    std::stable_sort(ready_.begin(), ready_.end(), [&](const T& a, const T& b) {
      if (a.header().step() != b.header().step()) return a.header().step() < b.header().step();
      return order(a.header().source_node().to_string()) < order(b.header().source_node().to_string());
    });
    if (!ready_.empty()) {
      latest_ = ready_.back();
      has_latest_ = true;
    }
  }

 private:
  std::deque<T> pending_;
  std::vector<T> ready_;
  T latest_;
  bool has_latest_ = false;
};

// --------------------------------------------------------------------------------------- outputs
// How many samples a port writes per step. kEveryStep (exactly one sample each time the node runs,
// checked by the host) lets consumers know the count without waiting for the producer's StepDone:
// the step protocol then costs one message less per hop.
enum class OutputRate { kAsWritten, kEveryStep };

class OutputBase {
 public:
  OutputBase(std::string port, std::string topic, const TypeOps& ops, QosKind qos, OutputRate rate)
      : port_(std::move(port)), topic_(std::move(topic)), ops_(ops), qos_(qos), rate_(rate) {}
  virtual ~OutputBase() = default;
  const std::string& port() const { return port_; }
  const std::string& topic() const { return topic_; }
  void BindTopic(std::string topic) { topic_ = std::move(topic); }   // (wiring: see InputBase)
  const TypeOps& ops() const { return ops_; }
  QosKind qos() const { return qos_; }
  OutputRate rate() const { return rate_; }
  uint64_t written() const { return written_; }
  void Attach(BusWriter* writer) { writer_ = writer; }

 protected:
  void WriteRaw(const void* sample) {
    if (writer_) writer_->Write(sample);
    ++written_;
  }

 private:
  std::string port_, topic_;
  const TypeOps& ops_;
  QosKind qos_;
  OutputRate rate_;
  BusWriter* writer_ = nullptr;
  uint64_t written_ = 0;
};

template <class T>
class Output final : public OutputBase {
 public:
  Output(const Node& owner, std::string port, std::string topic, QosKind qos, OutputRate rate)
      : OutputBase(std::move(port), std::move(topic), MessageTraits<T>::Ops(), qos, rate), owner_(owner) {}
  // Stamps the key and header (spacecraft id, sim time, step, source node) and writes. The spacecraft id
  // is the owner's; a shared node's (owner id 0) is the sample's own (it addresses each sample).
  void Write(T sample);

 private:
  const Node& owner_;
};

// An output whose type is known only at run time (by its TypeOps): the replay node's.
class AnyOutput final : public OutputBase {
 public:
  AnyOutput(const Node& owner, std::string port, std::string topic, const TypeOps& ops, QosKind qos)
      : OutputBase(std::move(port), std::move(topic), ops, qos, OutputRate::kAsWritten), owner_(owner) {}
  // `sample` is of this output's type; stamped like Output<T>::Write but keeping its own spacecraft id (a
  // replay of a fleet's recording writes each spacecraft's samples as they were), then written.
  void Write(void* sample);

 private:
  const Node& owner_;
};

// ---------------------------------------------------------------------------------- declarations
// A port as its node kind declares it, and a node's declaration: what the validation, the launcher, the
// recorder and the hosts of other processes know of a node without building it (docs/runtime.md,
// "Declared ports"). A kind's table is the one source: its node declares its ports from it
// (DeclareInput<T>(table, "port")), and the registry checks that a built node matches its declaration.
struct PortDecl {
  enum Direction { kIn, kOut };
  std::string port;
  Direction direction = kIn;
  std::string topic;               // the default topic (the scenario's `wiring` may rebind it)
  const TypeOps* ops = nullptr;
  QosKind qos = QosKind::kData;
  OutputRate rate = OutputRate::kAsWritten;   // (outputs)
  bool operator==(const PortDecl& o) const {
    return port == o.port && direction == o.direction && topic == o.topic && ops == o.ops && qos == o.qos &&
           rate == o.rate;
  }
  bool operator!=(const PortDecl& o) const { return !(*this == o); }
  std::string ToString() const;   // "in truth satsim/plant/truth PlantTruth data"
};
using PortTable = std::vector<PortDecl>;

template <class T>
PortDecl InPort(std::string port, std::string topic, QosKind qos = QosKind::kData) {
  return {std::move(port), PortDecl::kIn, std::move(topic), &MessageTraits<T>::Ops(), qos, OutputRate::kAsWritten};
}
template <class T>
PortDecl OutPort(std::string port, std::string topic, QosKind qos = QosKind::kData,
                 OutputRate rate = OutputRate::kAsWritten) {
  return {std::move(port), PortDecl::kOut, std::move(topic), &MessageTraits<T>::Ops(), qos, rate};
}
// Appends b's ports to a (a device kind's table: the common device ports, then its own).
PortTable Join(PortTable a, const PortTable& b);

struct NodeDeclaration {
  std::string name;
  PortTable ports;
  bool every_step = false;   // runs at every step of the run (Node::RunEveryStep)
  bool fixed_interval = false;   // after a step at t it always asks for t + the same interval (Node::AsksFixedInterval)
  // The first difference from `o` in words, "" when they declare the same (the order of ports aside):
  // what the registry's check of a built node against its kind's declaration reports.
  std::string Difference(const NodeDeclaration& o) const;
};

// ------------------------------------------------------------------------------------------ node
class Node {
 public:
  Node(std::string name, uint16_t spacecraft_id) : name_(std::move(name)), spacecraft_id_(spacecraft_id) {}
  virtual ~Node() = default;
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& name() const { return name_; }
  uint16_t spacecraft_id() const { return spacecraft_id_; }
  // Which unit of its kind this node is (the scenario's `instance`, 1 by default): every sample it writes
  // carries it (MsgHeader.instance_id), so two magnetometers are told apart by readers and recordings.
  uint16_t instance_id() const { return instance_id_; }
  void SetInstance(uint16_t id) { instance_id_ = id; }

  // Heavy set-up (files, models); called once in the process that runs the node.
  virtual void Initialize(const InitContext&) {}
  // Reads inputs, writes outputs; returns the next sim time [ns] the node must run (> ctx.t_ns),
  // or kNever. Throws on a failure: the host reports it and the run aborts.
  virtual int64_t Step(const StepContext& ctx) = 0;
  // After the last step: the node's figures of merit for summary.json.
  virtual void Finalize(nlohmann::json& metrics) {}

  const std::vector<std::unique_ptr<InputBase>>& inputs() const { return inputs_; }
  const std::vector<std::unique_ptr<OutputBase>>& outputs() const { return outputs_; }
  // What this node declared (its ports as bound now, and whether it runs at every step).
  NodeDeclaration Declaration() const;
  const StepContext& context() const { return context_; }
  void SetContext(const StepContext& ctx) { context_ = ctx; }
  // Whether the node runs at every step of the run (besides the times it asks for): set in its
  // constructor from its configuration, so every host of the scenario knows it.
  bool every_step() const { return every_step_; }
  // Whether the node promised that after a step at t it asks for t + P, with the same P at every step (or
  // kNever at every step): the host holds it to that, and in lockstep a node whose consumers count its
  // samples needs no StepDone after its first step (docs/runtime.md "Completion implied by the data").
  bool fixed_interval() const { return fixed_interval_; }

 protected:
  // A node that runs whenever anything runs, e.g. a GNSS receiver sampled at every step of a run whose
  // steps are hours long in coasts and a minute during burns, or a thruster that must see every command
  // at once. Its Step may still ask for times of its own (or return kNever).
  void RunEveryStep() { every_step_ = true; }
  // A node whose Step always returns ctx.t_ns + P for one P (a device sampled at its rate, a periodic law),
  // or always kNever: the clock then knows its next time without being told (see fixed_interval()).
  void AsksFixedInterval() { fixed_interval_ = true; }

  template <class T>
  Input<T>& DeclareInput(const std::string& port, const std::string& topic, QosKind qos = QosKind::kData) {
    auto p = std::make_unique<Input<T>>(port, topic, qos);
    Input<T>& ref = *p;
    inputs_.push_back(std::move(p));
    return ref;
  }
  template <class T>
  Output<T>& DeclareOutput(const std::string& port, const std::string& topic, QosKind qos = QosKind::kData,
                           OutputRate rate = OutputRate::kAsWritten) {
    auto p = std::make_unique<Output<T>>(*this, port, topic, qos, rate);
    Output<T>& ref = *p;
    outputs_.push_back(std::move(p));
    return ref;
  }
  // A port of the kind's table (PortDecl): its topic, QoS and rate come from the table; asking for a
  // port the table lacks, or with another type or direction, is a programming error (std::logic_error).
  template <class T>
  Input<T>& DeclareInput(const PortTable& table, const std::string& port) {
    const PortDecl& d = FindDecl(table, port, PortDecl::kIn, MessageTraits<T>::Ops());
    return DeclareInput<T>(port, d.topic, d.qos);
  }
  template <class T>
  Output<T>& DeclareOutput(const PortTable& table, const std::string& port) {
    const PortDecl& d = FindDecl(table, port, PortDecl::kOut, MessageTraits<T>::Ops());
    return DeclareOutput<T>(port, d.topic, d.qos, d.rate);
  }
  AnyOutput& DeclareAnyOutput(const std::string& port, const std::string& topic, const TypeOps& ops, QosKind qos) {
    auto p = std::make_unique<AnyOutput>(*this, port, topic, ops, qos);
    AnyOutput& ref = *p;
    outputs_.push_back(std::move(p));
    return ref;
  }

 private:
  static const PortDecl& FindDecl(const PortTable& table, const std::string& port, PortDecl::Direction direction,
                                  const TypeOps& ops);
  std::string name_;
  uint16_t spacecraft_id_;
  uint16_t instance_id_ = 1;
  std::vector<std::unique_ptr<InputBase>> inputs_;
  std::vector<std::unique_ptr<OutputBase>> outputs_;
  StepContext context_;
  bool every_step_ = false;
  bool fixed_interval_ = false;
};

template <class T>
void Output<T>::Write(T sample) {
  // A spacecraft's node writes its own spacecraft's id; a fleet's shared node (id 0, e.g. the ground
  // station) addresses each sample itself: it keeps the spacecraft id the sample carries.
  const uint16_t id = owner_.spacecraft_id() != 0 ? owner_.spacecraft_id() : ops().header(&sample).spacecraft_id;
  ops().stamp(&sample, id, {owner_.context().t_ns, owner_.context().step, owner_.name(), owner_.instance_id()});
  WriteRaw(&sample);
}

inline void AnyOutput::Write(void* sample) {
  ops().stamp(sample, ops().header(sample).spacecraft_id, {owner_.context().t_ns, owner_.context().step, owner_.name(), owner_.instance_id()});
  WriteRaw(sample);
}

}  // namespace satsim::runtime
