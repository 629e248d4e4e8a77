#include "satsim/runtime/inprocess_bus.h"

#include <algorithm>
#include <stdexcept>

namespace satsim::runtime {

class InProcessWriter final : public BusWriter {
 public:
  InProcessWriter(InProcessBus& bus, InProcessBus::Channel& ch) : bus_(bus), ch_(ch) { ++ch_.writers; }
  ~InProcessWriter() override { --ch_.writers; }
  void Write(const void* sample) override {
    for (SampleSink* s : ch_.sinks) s->OnSample(sample);
    { std::lock_guard<std::mutex> lock(bus_.mutex()); }
    bus_.cv().notify_all();
  }
  int matched() const override { return static_cast<int>(ch_.sinks.size()); }

 private:
  InProcessBus& bus_;
  InProcessBus::Channel& ch_;
};

class InProcessReader final : public BusReader {
 public:
  InProcessReader(InProcessBus::Channel& ch, SampleSink* sink) : ch_(ch), sink_(sink) { ch_.sinks.push_back(sink); }
  ~InProcessReader() override { ch_.sinks.erase(std::remove(ch_.sinks.begin(), ch_.sinks.end(), sink_), ch_.sinks.end()); }
  int matched() const override { return ch_.writers; }

 private:
  InProcessBus::Channel& ch_;
  SampleSink* sink_;
};

InProcessBus::Channel& InProcessBus::Open(const std::string& topic, const TypeOps& type) {
  Channel& ch = channels_[topic];
  if (ch.type && ch.type != &type && std::string(ch.type->type_name) != type.type_name) {
    throw std::invalid_argument("topic '" + topic + "' is used with two types: " + ch.type->type_name + " and " +
                                type.type_name);
  }
  ch.type = &type;
  return ch;
}

std::unique_ptr<BusWriter> InProcessBus::CreateWriter(const std::string& topic, const TypeOps& type, QosKind, uint16_t) {
  return std::make_unique<InProcessWriter>(*this, Open(topic, type));
}

std::unique_ptr<BusReader> InProcessBus::CreateReader(const std::string& topic, const TypeOps& type, QosKind,
                                                      SampleSink* sink, uint16_t) {
  return std::make_unique<InProcessReader>(Open(topic, type), sink);
}

}  // namespace satsim::runtime
