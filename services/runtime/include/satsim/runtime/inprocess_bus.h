// The in-process bus: a write is delivered synchronously to every subscriber of the topic, in
// subscription order. Used by `satsim run --inprocess`, unit tests and Monte Carlo.
#pragma once

#include <map>
#include <vector>

#include "satsim/runtime/bus.h"

namespace satsim::runtime {

class InProcessBus final : public Bus {
 public:
  // (`spacecraft` is ignored: in one process every input filters by its own spacecraft, InputBase.)
  std::unique_ptr<BusWriter> CreateWriter(const std::string& topic, const TypeOps& type, QosKind qos,
                                          uint16_t spacecraft = 0) override;
  std::unique_ptr<BusReader> CreateReader(const std::string& topic, const TypeOps& type, QosKind qos,
                                          SampleSink* sink, uint16_t spacecraft = 0) override;
  bool distributed() const override { return false; }

 private:
  struct Channel {
    const TypeOps* type = nullptr;
    std::vector<SampleSink*> sinks;
    int writers = 0;
  };
  Channel& Open(const std::string& topic, const TypeOps& type);
  std::map<std::string, Channel> channels_;
  friend class InProcessWriter;
  friend class InProcessReader;
};

}  // namespace satsim::runtime
