// The frames of a node process (DdsBus::Frames; a private header of dds_bus.cc, docs/runtime.md "Frames"): what
// the process's framed writers write waits here, per partition, until the host is about to wait; then it leaves as
// one Frame sample per partition. The frames read from the run's other processes are unpacked here and each
// sample in them is handed to the sinks of its topic, as a reader of that topic would have.
#pragma once

#include <spdlog/spdlog.h>

#include <map>
#include <mutex>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "satsim/runtime/dds_bus.h"
#include "satsim/runtime/message_traits.h"

namespace eprosima::fastdds::dds {
class DataWriter;
}

namespace satsim::runtime {

class DdsBus::Frames {
 public:
  Frames(Bus& bus, std::string process) : bus_(bus), process_(std::move(process)) {}
  ~Frames() {
    for (auto& [topic, sinks] : sinks_) {
      for (auto& s : sinks) s.type->destroy(s.scratch);
    }
  }

  // ---- the writing side (the host's thread)
  void AddOut(uint16_t spacecraft, eprosima::fastdds::dds::DataWriter* w) {
    std::lock_guard<std::mutex> lock(out_mutex_);
    Out& o = outs_[spacecraft];
    if (o.writer) throw std::logic_error("process '" + process_ + "' has two frames for spacecraft " + std::to_string(spacecraft));
    o.writer = w;
    o.frame.spacecraft_id(spacecraft);
    o.frame.header().source_node(process_);
  }
  void RemoveOut(uint16_t spacecraft) {
    std::lock_guard<std::mutex> lock(out_mutex_);
    outs_.erase(spacecraft);
  }
  bool HasOut(uint16_t spacecraft) const {
    std::lock_guard<std::mutex> lock(out_mutex_);
    return outs_.count(spacecraft) > 0;
  }
  // A framed writer's sample, as serialized on its topic, waits for the next Send.
  // (`spacecraft`: the writer's, which is also its frame's partition.)
  void Append(uint16_t spacecraft, const std::string& topic, const SampleHeader& h, const uint8_t* cdr, uint32_t length) {
    std::lock_guard<std::mutex> lock(out_mutex_);
    Out& o = outs_.at(spacecraft);
    msg::FramedSample s;
    s.topic(topic);
    s.spacecraft_id(spacecraft);
    s.cdr().assign(cdr, cdr + length);
    o.frame.samples().push_back(std::move(s));
    o.frame.header().sim_time_ns(h.sim_time_ns);
    o.frame.header().step(h.step);
    pending_ = true;
  }
  // Writes every frame that holds something (Write: the DDS write; false if it failed).
  template <class Write>
  void Send(Write write) {
    std::lock_guard<std::mutex> lock(out_mutex_);
    if (!pending_) return;
    pending_ = false;
    for (auto& [spacecraft, o] : outs_) {
      if (o.frame.samples().empty()) continue;
      o.frame.seq(o.seq++);
      if (!write(o.writer, &o.frame)) {
        throw std::runtime_error("DDS write failed on the frame of process '" + process_ + "' (" +
                                 std::to_string(o.frame.samples().size()) + " samples)");
      }
      o.frame.samples().clear();
    }
  }

  // ---- the reading side
  void AddSink(const std::string& topic, const TypeOps& type, SampleSink* sink, uint16_t spacecraft) {
    std::lock_guard<std::mutex> lock(dispatch_mutex_);
    sinks_[topic].push_back({sink, &type, spacecraft, type.create()});
  }
  // A sample of this process's own framed writer: its sinks here get it at once (as the in-process delivery of a
  // DDS writer to a reader of the same participant would).
  void DeliverLocal(const std::string& topic, uint16_t spacecraft, const void* sample, const WriterId& writer) {
    bool any = false;
    {
      std::lock_guard<std::mutex> lock(dispatch_mutex_);
      auto it = sinks_.find(topic);
      if (it == sinks_.end()) return;
      for (auto& s : it->second) {
        if (!SpacecraftFeeds(spacecraft, s.spacecraft)) continue;
        s.sink->OnSampleFrom(sample, writer);
        any = true;
      }
    }
    if (any) Notify();
  }
  // A frame of process `from`, written by `writer`: each sample to the sinks of its topic, in the frame's order.
  // `topics`: what that process writes; anything else in its frame is refused.
  void Dispatch(const msg::Frame& f, const WriterId& writer, const std::string& from, const std::set<std::string>& topics) {
    bool any = false;
    {
      std::lock_guard<std::mutex> lock(dispatch_mutex_);
      for (const auto& s : f.samples()) {
        if (!topics.count(s.topic())) {
          Refuse(from, "a sample on " + s.topic() + ", a topic that process does not write");
          continue;
        }
        auto it = sinks_.find(s.topic());
        if (it == sinks_.end()) continue;   // (for another process: a frame goes to every reader of any of its samples)
        for (auto& sink : it->second) {
          if (!SpacecraftFeeds(s.spacecraft_id(), sink.spacecraft)) continue;
          if (!sink.type->from_cdr(s.cdr().data(), s.cdr().size(), sink.scratch)) {
            Refuse(from, "a sample on " + s.topic() + " that does not decode as " + sink.type->type_name);
            continue;
          }
          sink.sink->OnSampleFrom(sink.scratch, writer);
          any = true;
        }
      }
    }
    if (any) Notify();
  }
  // A gap in a process's frame numbers: frames are reliable, so this is a lost frame (its samples never come: the
  // readers waiting for them time out naming their producers).
  void Gap(const std::string& from, uint16_t spacecraft, uint64_t expected, uint64_t got) {
    std::lock_guard<std::mutex> lock(dispatch_mutex_);
    spdlog::error("frame {} of process '{}' (spacecraft {}) arrived where {} was due: {} frame(s) lost", got, from,
                  spacecraft, expected, got - expected);
  }
  uint64_t refused() const {
    std::lock_guard<std::mutex> lock(dispatch_mutex_);
    return refused_;
  }
  // (A frame reader, no lock held, after what it took was dispatched) Bus::Delivered.
  void Delivered() { bus_.Delivered(); }

 private:
  struct Out {
    eprosima::fastdds::dds::DataWriter* writer = nullptr;
    msg::Frame frame;
    uint64_t seq = 0;
  };
  struct Sink {
    SampleSink* sink;
    const TypeOps* type;
    uint16_t spacecraft;
    void* scratch;   // the decoded sample (the sink copies what it needs)
  };
  void Notify() {
    { std::lock_guard<std::mutex> l(bus_.mutex()); }
    bus_.cv().notify_all();
  }
  // Caller holds dispatch_mutex_.
  void Refuse(const std::string& from, const std::string& what) {
    ++refused_;
    if (logged_.insert(from + "|" + what).second) {
      spdlog::warn("refused {} in the frame of process '{}'; further ones like it are counted, not logged", what, from);
    }
  }
  Bus& bus_;
  std::string process_;
  mutable std::mutex out_mutex_;
  std::map<uint16_t, Out> outs_;
  bool pending_ = false;
  mutable std::mutex dispatch_mutex_;
  std::unordered_map<std::string, std::vector<Sink>> sinks_;
  uint64_t refused_ = 0;
  std::set<std::string> logged_;
};

}  // namespace satsim::runtime
