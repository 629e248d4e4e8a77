// Binds each generated message type to its DDS type support (TypeOps).
#pragma once

#include <fastdds/dds/topic/TopicDataType.hpp>

#include "satsimPubSubTypes.h"
#include "satsim.h"
#include "satsim/runtime/bus.h"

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
          }};                                                                                     \
      return ops;                                                                                 \
    }                                                                                             \
  };

SATSIM_MESSAGE_TRAITS(StepBegin)
SATSIM_MESSAGE_TRAITS(StepDone)
SATSIM_MESSAGE_TRAITS(PlantTruth)
SATSIM_MESSAGE_TRAITS(Environment)
SATSIM_MESSAGE_TRAITS(OrbitEvent)
SATSIM_MESSAGE_TRAITS(DeviceFailureCommand)
SATSIM_MESSAGE_TRAITS(DeviceFailureStatus)
SATSIM_MESSAGE_TRAITS(MagnetometerMeasurement)
SATSIM_MESSAGE_TRAITS(GnssMeasurement)
SATSIM_MESSAGE_TRAITS(AttitudeMeasurement)
SATSIM_MESSAGE_TRAITS(MagnetorquerCommand)
SATSIM_MESSAGE_TRAITS(MagnetorquerStatus)
SATSIM_MESSAGE_TRAITS(MagnetorquerActuation)
SATSIM_MESSAGE_TRAITS(CmgCommand)
SATSIM_MESSAGE_TRAITS(CmgStatus)
SATSIM_MESSAGE_TRAITS(CmgActuation)
SATSIM_MESSAGE_TRAITS(SolarArrayCommand)
SATSIM_MESSAGE_TRAITS(SolarArrayStatus)
SATSIM_MESSAGE_TRAITS(SolarArrayActuation)
SATSIM_MESSAGE_TRAITS(ThrusterCommand)
SATSIM_MESSAGE_TRAITS(ThrusterStatus)
SATSIM_MESSAGE_TRAITS(ThrusterActuation)
SATSIM_MESSAGE_TRAITS(FswStatus)
SATSIM_MESSAGE_TRAITS(FswTelemetry)
SATSIM_MESSAGE_TRAITS(Telecommand)
SATSIM_MESSAGE_TRAITS(TelecommandAck)
SATSIM_MESSAGE_TRAITS(CorrectionPlan)

#undef SATSIM_MESSAGE_TRAITS

}  // namespace satsim::runtime
