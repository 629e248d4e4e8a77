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

}  // namespace satsim::runtime
