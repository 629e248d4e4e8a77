// Binds each generated message type to its DDS type support (TypeOps).
#pragma once

#include <fastdds/dds/topic/TopicDataType.hpp>

#include <string>

#include "satsimPubSubTypes.h"
#include "satsim.h"
#include "satsim/runtime/bus.h"
#include "satsim/runtime/raw_type.h"

namespace satsim::runtime {

template <class T>
struct MessageTraits;

#define SATSIM_MESSAGE_TRAITS(T)                                                                  \
  template <>                                                                                     \
  struct MessageTraits<::satsim::msg::T> {                                                        \
    static const TypeOps& Ops() {                                                                 \
      static const TypeOps ops{                                                                   \
          "satsim::msg::" #T,                                                                     \
          []() -> eprosima::fastdds::dds::TopicDataType* { return new ::satsim::msg::T##PubSubType(); }, \
          []() -> void* { return new ::satsim::msg::T(); },                                       \
          [](void* p) { delete static_cast<::satsim::msg::T*>(p); },                              \
          [](const void* p) {                                                                     \
            const auto& h = static_cast<const ::satsim::msg::T*>(p)->header();                   \
            return SampleHeader{h.sim_time_ns(), h.step(), h.source_node().to_string()};          \
          },                                                                                      \
          &MessageTraits<::satsim::msg::T>::RawOps, false,                                        \
          [](void* p, uint16_t id, const SampleHeader& h) {                                       \
            auto& s = *static_cast<::satsim::msg::T*>(p);                                         \
            s.spacecraft_id(id);                                                                  \
            s.header().sim_time_ns(h.sim_time_ns);                                                \
            s.header().step(h.step);                                                              \
            s.header().source_node(h.source_node);                                                \
          }};                                                                                     \
      return ops;                                                                                 \
    }                                                                                             \
    static const TypeOps& RawOps() {                                                              \
      static const TypeOps ops = MakeRawOps<::satsim::msg::T##PubSubType>("satsim::msg::" #T);     \
      return ops;                                                                                 \
    }                                                                                             \
  };

#define SATSIM_ALL_MESSAGE_TYPES(X) \
  X(StepBegin) \
  X(StepDone) \
  X(PlantTruth) \
  X(Environment) \
  X(OrbitEvent) \
  X(DeviceFailureCommand) \
  X(DeviceFailureStatus) \
  X(MagnetometerMeasurement) \
  X(GnssMeasurement) \
  X(AttitudeMeasurement) \
  X(MagnetorquerCommand) \
  X(MagnetorquerStatus) \
  X(MagnetorquerActuation) \
  X(CmgCommand) \
  X(CmgStatus) \
  X(CmgActuation) \
  X(SolarArrayCommand) \
  X(SolarArrayStatus) \
  X(SolarArrayActuation) \
  X(ThrusterCommand) \
  X(ThrusterStatus) \
  X(ThrusterActuation) \
  X(AttitudeCommand) \
  X(FswStatus) \
  X(FswTelemetry) \
  X(Telecommand) \
  X(TelecommandAck) \
  X(CorrectionPlan)

SATSIM_ALL_MESSAGE_TYPES(SATSIM_MESSAGE_TRAITS)
// The recording taps' batches (not a recorded topic: the recorder unpacks them; docs/recording.md).
SATSIM_MESSAGE_TRAITS(TapBatch)
#undef SATSIM_MESSAGE_TRAITS

// The type support of a generated type by its name ("satsim::msg::PlantTruth"); nullptr if unknown.
const TypeOps* FindTypeOps(const std::string& type_name);

}  // namespace satsim::runtime
