// The topic table (topics.h's SATSIM_TOPICS) as rows a program can read: what the ICD test, the port
// check and tools compare against.
#pragma once

#include <string>
#include <vector>

#include "satsim/runtime/bus.h"

namespace satsim::runtime {

struct TopicRow {
  const char* constant;    // the name in code (topics::kPlantTruth)
  const char* topic;       // "satsim/plant/truth"; for a per-process row the prefix of "<topic>/<process>"
  std::string type_name;   // "satsim::msg::PlantTruth"
  QosKind qos;
  bool per_process;
};

const std::vector<TopicRow>& TopicTable();
// The row of a topic name (a per-process row matches "<prefix>/<one more level>"); nullptr if none.
const TopicRow* FindTopicRow(const std::string& topic);

// The telecommand path: the operator's uplink, the ground station's telecommands and the FSW's ACKs. DDS Security
// encrypts these topics (docs/security.md), and they never travel in frames (docs/runtime.md "Frames"), which are
// signed only.
const std::vector<std::string>& TelecommandPathTopics();
// Whether a topic's samples may travel in frames: not the telecommand path, not state (transient-local: a late
// reader must get the last sample from its own writer).
bool FrameableTopic(const std::string& topic, QosKind qos);

}  // namespace satsim::runtime
